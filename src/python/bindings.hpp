#pragma once
// The pieces of the `flockbox` Python module, one bind_* per concept (module.cpp calls them).
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "scenario/scenario.hpp"

namespace flockbox::python {

/// A validated scenario plus the document it came from, so that a batch member can be re-drawn
/// with another seed exactly as `flockbox run --seed` does.
struct PyScenario {
  nlohmann::json doc;     ///< the input document, overrides applied (before validation)
  std::string source;     ///< file name or "<dict>", for messages
  std::shared_ptr<const Scenario> model;
};

/// Validates doc (throws ScenarioError); seed/steps as `flockbox run --seed/--steps`.
PyScenario make_scenario(nlohmann::json doc, const std::string& source);
PyScenario with_seed(const PyScenario& s, unsigned long long seed);
/// A seed given from Python under the one seed rule (scenario/seed.hpp): an int (or anything with
/// __index__, not a bool) in [0, 2^64 - 1]; else ScenarioError "<what> = <repr>: <rule>".
std::uint64_t seed_arg(pybind11::handle value, const std::string& what);

class SimHandle;
/// The SimHandle inside a flockbox.Simulation (throws TypeError for anything else).
SimHandle& handle_of(pybind11::handle sim);

void bind_scenario(pybind11::module_& m);
void bind_simulation(pybind11::module_& m);
void bind_batch(pybind11::module_& m);
void bind_run(pybind11::module_& m);

}  // namespace flockbox::python
