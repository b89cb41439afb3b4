// flockbox.Scenario, flockbox.load_scenario, flockbox.ScenarioError.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "python/bindings.hpp"
#include "python/py_json.hpp"
#include "python/arrays.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "scenario/scenario_schema.hpp"
#include "scenario/seed.hpp"

namespace py = pybind11;

namespace flockbox::python {

PyScenario make_scenario(nlohmann::json doc, const std::string& source) {
  PyScenario s;
  s.model = std::make_shared<const Scenario>(load_scenario(doc, source));
  s.field = make_field(s.model->field);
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
    PyObject* index = PyNumber_Index(value.ptr());  // fails for e.g. a float or non-scalar numpy array
    if (index == nullptr) {
      PyErr_Clear();
    } else {
      const std::string text = py::str(py::reinterpret_steal<py::object>(index));
      if (const auto s = seed_from_text(text)) return *s;
    }
  }
  throw ScenarioError(what + " = " + std::string(py::repr(value)) + ": " + kSeedRule);
}

namespace {

const std::string& filter_name(const std::string& f) { return f; }  // the registered name

// points as an (m, 2) float64 array (a single (2,) point is (1, 2)); `what` names the caller.
DoubleArray points_arg(py::handle obj, const std::string& what, bool& single) {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a) throw py::value_error(what + ": points are not convertible to a float64 array");
  single = a.ndim() == 1 && a.shape(0) == 2;
  if (!single && !(a.ndim() == 2 && a.shape(1) == 2))
    throw py::value_error(what + ": points must have shape (m, 2) or (2,) (x, y in m)");
  return a;
}

template <class F>
py::array field_map(const PyScenario& s, py::handle pts, const std::string& what, int width, F&& f) {
  bool single = false;
  const DoubleArray a = points_arg(pts, what, single);
  const py::ssize_t m = single ? 1 : a.shape(0);
  std::vector<py::ssize_t> shape{m};
  if (width == 2) shape.push_back(2);
  if (width == 4) shape.insert(shape.end(), {2, 2});
  auto out = make_array<double>(shape, [&](double* q) {
    for (py::ssize_t k = 0; k < m; ++k) f(*s.field, Vec2(a.data()[2 * k], a.data()[2 * k + 1]), q + width * k);
  });
  if (!single) return std::move(out);
  std::vector<py::ssize_t> one(shape.begin() + 1, shape.end());
  return out.reshape(one);
}

py::dict obstacle_dict(const ObstacleDef& o) {
  py::dict d;
  auto xy = [](const Vec2& v) { return py::make_tuple(v.x(), v.y()); };
  switch (o.kind) {
    case ObstacleDef::Kind::kCircle:
      d["kind"] = "circle";
      d["center"] = xy(o.center);
      d["radius"] = o.radius;
      break;
    case ObstacleDef::Kind::kBox:
      d["kind"] = "box";
      d["center"] = xy(o.center);
      d["half_extents"] = xy(o.half_extents);
      d["angle"] = o.angle;
      break;
    case ObstacleDef::Kind::kPolygon: {
      d["kind"] = "polygon";
      py::list v;
      for (const Vec2& p : o.vertices) v.append(xy(p));
      d["vertices"] = v;
      break;
    }
  }
  return d;
}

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
      .def_property_readonly("name", [](const PyScenario& s) { return s.model->name; }, "the scenario's name")
      .def_property_readonly("n", [](const PyScenario& s) { return s.model->n; }, "number of agents")
      .def_property_readonly("leader", [](const PyScenario& s) { return s.model->leader; }, "the leader's index")
      .def_property_readonly("dt", [](const PyScenario& s) { return s.model->dt; }, "step (s)")
      .def_property_readonly("steps", [](const PyScenario& s) { return s.model->steps; }, "steps of a full run")
      .def_property_readonly("seed", [](const PyScenario& s) { return s.model->seed; },
                             "the run seed: random initial states, sensing noise (unless sensing.noise_seed) and the radio")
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
      .def_property_readonly("radius", [](const PyScenario& s) { return s.model->radius; }, "agent body radius (m)")
      .def_property_readonly("source_position", [](const PyScenario& s) {
        const Vec2 p = s.field->source();
        return make_array<double>({2}, [&](double* q) { q[0] = p.x(); q[1] = p.y(); }); },
        "(2,) m: the field's source, argmax J")
      .def_property_readonly("obstacles", [](const PyScenario& s) {
        py::list l;
        for (const ObstacleDef& o : s.model->obstacles) l.append(obstacle_dict(o));
        return l; },
        "The static obstacles (clutter and maps expanded), one dict each: {'kind': 'circle', 'center', "
        "'radius'} | {'kind': 'box', 'center', 'half_extents', 'angle' (rad)} | {'kind': 'polygon', "
        "'vertices' (CCW)}; m. The arena walls are in arena.")
      .def_property_readonly("arena", [](const PyScenario& s) -> py::object {
        const ArenaDef& a = s.model->arena;
        if (!a.enabled) return py::none();
        py::dict d;
        d["xmin"] = a.xmin; d["ymin"] = a.ymin; d["xmax"] = a.xmax; d["ymax"] = a.ymax;
        d["wall_thickness"] = a.wall_thickness;
        return d; }, "The arena's interior {'xmin', 'ymin', 'xmax', 'ymax', 'wall_thickness'} (m), or None without walls")
      .def("J", [](const PyScenario& s, py::handle pts) {
        return field_map(s, pts, "J", 1, [](const SignalField& f, const Vec2& p, double* q) { q[0] = f.value(p); }); },
        py::arg("points"), "J at points (m, 2) m -> (m,) signal (a (2,) point gives a scalar array), noise-free")
      .def("grad_J", [](const PyScenario& s, py::handle pts) {
        return field_map(s, pts, "grad_J", 2, [](const SignalField& f, const Vec2& p, double* q) {
          const Vec2 g = f.gradient(p); q[0] = g.x(); q[1] = g.y(); }); },
        py::arg("points"), "grad J at points (m, 2) m -> (m, 2) signal/m (a (2,) point gives (2,)), noise-free")
      .def("hessian_J", [](const PyScenario& s, py::handle pts) {
        return field_map(s, pts, "hessian_J", 4, [](const SignalField& f, const Vec2& p, double* q) {
          const Mat2 H = f.hessian(p); q[0] = H(0, 0); q[1] = H(0, 1); q[2] = H(1, 0); q[3] = H(1, 1); }); },
        py::arg("points"), "Hessian of J at points (m, 2) m -> (m, 2, 2) (a (2,) point gives (2, 2)), noise-free")
      .def(py::pickle(
          [](const PyScenario& s) { return py::make_tuple(s.doc.dump(), s.source); },
          [](const py::tuple& t) {
            if (py::len(t) != 2) throw std::runtime_error("Scenario: bad pickle state");
            return make_scenario(nlohmann::json::parse(t[0].cast<std::string>()), t[1].cast<std::string>());
          }))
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

  m.def("scenario_keys", [] {
        py::list out;
        for (const KeyDoc& k : scenario_key_docs()) {
          py::dict d;
          d["key"] = k.key;
          d["type"] = k.type;
          d["default"] = k.def;
          d["unit"] = k.unit;
          d["rule"] = k.rule;
          d["meaning"] = k.meaning;
          d["applies"] = k.applies;
          out.append(d);
        }
        return out;
      }, R"doc(
Every scenario key, from the loader's own key tables (as ``flockbox keys``): a list of dicts with 'key' (dotted),
'type', 'default' (as JSON text, or 'auto', 'required', 'none'), 'unit', 'rule', 'meaning' and 'applies' (when
the key is read; '' = always).)doc");

  m.def("bench_scene", [](int n, const std::string& filter, long steps) { return from_json(bench_scene(n, filter, steps)); },
        py::arg("n"), py::arg("filter") = "flockbox", py::arg("steps") = 1000,
        "The benchmark scene as a dict (bench/bench_step.cpp): n agents, mean degree ~6, dt = 0.01 s.");
}

}  // namespace flockbox::python
