#include "sim/reference_run.hpp"

#include "sim/simulation.hpp"

namespace flockbox {

double leader_alone_time_to_source(const Scenario& scenario) {
  // The same model with the followers removed: what the leader's own law, navigation and obstacle handling
  // (the run's filter and obstacle rows) need from this start.
  Scenario solo = scenario;
  solo.n = 1;
  solo.initial = {scenario.initial.at(static_cast<std::size_t>(scenario.leader))};
  solo.leader = 0;
  solo.random_init.enabled = false;
  solo.graph = GraphMode::kDynamic;
  Simulation sim(solo);
  while (!sim.done() && sim.stats().time_to_source < 0) sim.step();
  return sim.stats().time_to_source;
}

}  // namespace flockbox
