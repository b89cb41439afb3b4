// Hop relay (message, every agent, always on): the hop count to the leader, h_L = 0 and h_i = 1 + the least
// of the neighbours' previous broadcasts (kNoHops when none). flow_and_spacing's parents are the neighbours
// with a smaller count.
#include <algorithm>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

void apply(BehaviourContext& x, NominalCommand&) {
  FlowMessages& flow = x.flow;
  if (x.view.self.is_leader) {
    flow.hops = 0;
  } else if (!flow.hops_previous.empty()) {
    for (const NeighborMessage& nb : x.view.neighbors)
      flow.hops = std::min(flow.hops, flow.hops_previous[static_cast<std::size_t>(nb.id)] + 1);
    flow.hops = std::min(flow.hops, FlowMessages::kNoHops);
  }
}

bool enabled(const LivenessOptions&) { return true; }

}  // namespace

const Behaviour& hop_relay_behaviour() {
  static const Behaviour b{"hop_relay", Combine::kMessage, enabled, apply};
  return b;
}

}  // namespace flockbox
