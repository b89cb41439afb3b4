// Hop relay (message, every agent, always on): the hop count to the leader, h_L = 0 and h_i = 1 + the least
// count the neighbours' messages carry (kNoHops when none; a late or lost message carries an older count). flow_and_spacing's parents are the neighbours
// with a smaller count.
#include <algorithm>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

void apply(BehaviourContext& x, NominalCommand&) {
  FlowMessages& flow = x.flow;
  if (x.view.self.is_leader) {
    flow.hops = 0;
    return;
  }
  for (const NeighborMessage& nb : x.view.neighbors) flow.hops = std::min(flow.hops, nb.hops + 1);
  flow.hops = std::min(flow.hops, FlowMessages::kNoHops);
}

bool enabled(const LivenessOptions&) { return true; }

}  // namespace

const Behaviour& hop_relay_behaviour() {
  static const Behaviour b{"hop_relay", Combine::kMessage, enabled, apply};
  return b;
}

}  // namespace flockbox
