// flockbox.Scenario, flockbox.load_scenario, flockbox.ScenarioError.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "python/bindings.hpp"
#include "python/py_json.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "scenario/seed.hpp"

namespace py = pybind11;

namespace flockbox::python {

PyScenario make_scenario(nlohmann::json doc, const std::string& source) {
  PyScenario s;
  s.model = std::make_shared<const Scenario>(load_scenario(doc, source));
  s.doc = std::move(doc);
  s.source = source;
  return s;
}

PyScenario with_seed(const PyScenario& s, unsigned long long seed) {
  nlohmann::json doc = s.doc;
  doc["seed"] = seed;
  return make_scenario(std::move(doc), s.source);
}

std::uint64_t seed_arg(py::handle value, const std::string& what) {
  // Through the decimal text, so -1 and 2**64 meet the same check as `flockbox run --seed`.
  if (!PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr())) {
    const std::string text = py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())));
    if (const auto s = seed_from_text(text)) return *s;
  }
  throw ScenarioError(what + " = " + std::string(py::repr(value)) + ": " + kSeedRule);
}

namespace {

const std::string& filter_name(const std::string& f) { return f; }  // the registered name

// The CLI's order: overrides (--set), then --seed, then --steps (run_command / run_scenario).
PyScenario load(py::object source, py::object seed, std::optional<long> steps,
                std::optional<py::dict> overrides) {
  nlohmann::json doc;
  std::string label;
  if (py::isinstance<py::dict>(source)) {
    doc = to_json(source, "scenario");
    label = "<dict>";
  } else {
    label = py::str(py::module_::import("os").attr("fspath")(source));
    doc = read_scenario_json(label);
  }
  if (overrides)
    for (auto kv : *overrides) {
      const std::string key = py::str(kv.first);
      set_dotted(doc, key, to_json(kv.second, key));
    }
  if (!seed.is_none()) doc["seed"] = seed_arg(seed, "load_scenario: seed");
  if (steps) doc["steps"] = *steps;
  return make_scenario(std::move(doc), label);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);

  py::class_<PyScenario>(m, "Scenario", R"doc(
A validated scenario (the constant model of one experiment; keys in docs/scenario-schema.md).

Build one with :func:`load_scenario` (a JSON file or a dict). Random initial states are drawn from the
seed at load, exactly as ``flockbox run`` does.)doc")
      .def_property_readonly("name", [](const PyScenario& s) { return s.model->name; })
      .def_property_readonly("n", [](const PyScenario& s) { return s.model->n; }, "number of agents")
      .def_property_readonly("leader", [](const PyScenario& s) { return s.model->leader; }, "the leader's index")
      .def_property_readonly("dt", [](const PyScenario& s) { return s.model->dt; }, "step (s)")
      .def_property_readonly("steps", [](const PyScenario& s) { return s.model->steps; }, "steps of a full run")
      .def_property_readonly("seed", [](const PyScenario& s) { return s.model->seed; })
      .def_property_readonly("filter", [](const PyScenario& s) { return std::string(filter_name(s.model->safety.filter)); },
                             "safety filter: 'off', 'paper' or 'flockbox'")
      .def_property_readonly("source", [](const PyScenario& s) { return s.source; }, "file name, or '<dict>'")
      .def_property_readonly(
          "initial_positions",
          [](const PyScenario& s) {
            py::array_t<double> a({s.model->n, 2});
            auto w = a.mutable_unchecked<2>();
            for (int i = 0; i < s.model->n; ++i) {
              w(i, 0) = s.model->initial[i].p.x();
              w(i, 1) = s.model->initial[i].p.y();
            }
            return a;
          },
          "(n, 2) float64, m: the initial positions (drawn from the seed for agents.random)")
      .def("to_dict", [](const PyScenario& s) { return from_json(s.model->json); },
           "The resolved document (defaults filled in), as written to scenario.resolved.json.")
      .def("with_seed", [](const PyScenario& s, py::handle seed) { return with_seed(s, seed_arg(seed, "with_seed: seed")); },
           py::arg("seed"), "The same document re-drawn with another seed.")
      .def("__repr__", [](const PyScenario& s) {
        return "<flockbox.Scenario '" + s.model->name + "' n=" + std::to_string(s.model->n) +
               " seed=" + std::to_string(s.model->seed) + " filter=" + filter_name(s.model->safety.filter) + ">";
      });

  m.def("load_scenario", &load, py::arg("source"), py::kw_only(), py::arg("seed") = py::none(),
        py::arg("steps") = py::none(), py::arg("overrides") = py::none(), R"doc(
Load and validate a scenario.

source: a path to a scenario JSON file, or a dict with the same keys.
seed: overrides the scenario's seed (as ``flockbox run --seed``).
steps: overrides the number of steps (as ``--steps``).
overrides: {"dotted.key": value}, e.g. {"safety.filter": "paper", "agents.count": 12} (as ``--set``).

Raises ScenarioError (a ValueError) with the CLI's one-line message naming the key, the value and the
rule broken; unknown keys are errors.)doc");

  m.def("bench_scene", [](int n, const std::string& filter, long steps) { return from_json(bench_scene(n, filter, steps)); },
        py::arg("n"), py::arg("filter") = "flockbox", py::arg("steps") = 1000,
        "The benchmark scene as a dict (bench/bench_step.cpp): n agents, mean degree ~6, dt = 0.01 s.");
}

}  // namespace flockbox::python
