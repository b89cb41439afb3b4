#pragma once
// A short recorded run shared by the viz tests: the default scenario, a few recorded steps, live
// SimData snapshots kept next to the folder so the read-back can be compared with what was simulated.
#include <filesystem>
#include <vector>

#include "scenario/scenario_loader.hpp"
#include "sim/run.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"

namespace fbtest {

struct RecordedFixture {
  std::filesystem::path dir;
  std::vector<flockbox::SimData> live;  ///< every recorded step as the simulation had it
};

/// Runs assets/scenarios/default.json for `steps` steps, recording every `every`-th, into a scratch folder
/// (trace_format: "csv" or "hdf5").
inline RecordedFixture recorded_default(const std::string& name, long steps = 60, int every = 10,
                                        const std::string& trace_format = "csv") {
  RecordedFixture f;
  f.dir = scratch_dir(name) / "run";
  nlohmann::json d = flockbox::read_scenario_json((source_dir() / "assets/scenarios/default.json").string());
  d["steps"] = steps;
  d["record_every"] = every;
  d["trace_format"] = trace_format;
  flockbox::RunOptions o;
  o.out_dir = f.dir;
  o.observer = [&f, every](const flockbox::Simulation& sim, bool last) {
    if (sim.data().step % every == 0 || last) f.live.push_back(sim.data());  // the recorder's rule
  };
  flockbox::run_scenario(d, o);
  return f;
}

}  // namespace fbtest
