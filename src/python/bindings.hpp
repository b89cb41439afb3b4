#pragma once
// The pieces of the `flockbox` Python module, one bind_* per concept (module.cpp calls them).
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "field/signal_field.hpp"
#include "scenario/scenario.hpp"

namespace flockbox::python {

/// A validated scenario plus the document it came from, so that a batch member can be re-drawn
/// with another seed exactly as `flockbox run --seed` does.
struct PyScenario {
  nlohmann::json doc;     ///< the input document, overrides applied (before validation)
  std::string source;     ///< file name or "<dict>", for messages
  std::shared_ptr<const Scenario> model;
  std::shared_ptr<const SignalField> field;  ///< the scenario's J (const: safe to share between threads)
};

/// Validates doc (throws ScenarioError); seed/steps as `flockbox run --seed/--steps`.
PyScenario make_scenario(nlohmann::json doc, const std::string& source);
PyScenario with_seed(const PyScenario& s, unsigned long long seed);
/// A seed given from Python under the one seed rule (scenario/seed.hpp): an int (or anything with
/// __index__, not a bool) in [0, 2^64 - 1]; else ScenarioError "<what> = <repr>: <rule>".
std::uint64_t seed_arg(pybind11::handle value, const std::string& what);

/// SplitMix64 step: the next seed for reset(seed=None) (Simulation, BatchSimulation), a pure function of
/// the previous state, so episodes drawn this way are reproducible.
inline std::uint64_t next_seed(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class SimHandle;
/// The SimHandle inside a flockbox.Simulation, or nullptr for anything else.
SimHandle* sim_handle_or_null(pybind11::handle sim);

void bind_scenario(pybind11::module_& m);
void bind_simulation(pybind11::module_& m);
void bind_batch(pybind11::module_& m);
void bind_run(pybind11::module_& m);
void bind_safety(pybind11::module_& m);

}  // namespace flockbox::python
