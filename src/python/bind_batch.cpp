// flockbox.BatchSimulation: B independent simulations stepped on a thread pool, stacked arrays, and
// the Gymnasium reset/step return conventions (without depending on Gymnasium).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <thread>

#include "field/signal_field.hpp"
#include "python/args.hpp"
#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/py_json.hpp"
#include "python/sim_handle.hpp"
#include "python/thread_pool.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/seed.hpp"
#include "world/world.hpp"

namespace py = pybind11;

namespace flockbox::python {
namespace {

struct PyBatch {
  PyScenario base;
  std::vector<unsigned long long> seeds;        // (B)
  std::vector<std::unique_ptr<SimHandle>> sims;  // (B)
  std::unique_ptr<ThreadPool> pool;
  int n = 0;
  bool stepping = false;
  std::uint64_t seed_state = 0;  // reset(seed=None) draws fresh seeds from here

  py::ssize_t size() const { return static_cast<py::ssize_t>(sims.size()); }

  // (Re)builds members `which` with their seeds, in parallel, without the GIL.
  void build(const std::vector<int>& which) {
    py::gil_scoped_release nogil;
    pool->parallel_for(static_cast<int>(which.size()), [&](int k) {
      const int b = which[static_cast<size_t>(k)];
      const PyScenario s = with_seed(base, seeds[static_cast<size_t>(b)]);
      sims[static_cast<size_t>(b)] = std::make_unique<SimHandle>(*s.model, std::nullopt, false);
    });
  }

  // (B x n x d) stacked export of one per-member array.
  template <class T, class F>
  py::array_t<T> stacked(py::ssize_t d, F&& f) const {
    std::vector<py::ssize_t> shape{size(), n};
    if (d > 1) shape.push_back(d);
    return make_array<T>(shape, [&](T* p) {
      for (size_t b = 0; b < sims.size(); ++b) f(*sims[b], p + b * static_cast<size_t>(n) * static_cast<size_t>(d));
    });
  }

  py::dict obs() const {
    py::dict o;
    o["positions"] = stacked<double>(2, [](const SimHandle& h, double* p) { h.positions(p); });
    o["headings"] = stacked<double>(1, [](const SimHandle& h, double* p) { h.headings(p); });
    o["speeds"] = stacked<double>(1, [](const SimHandle& h, double* p) { h.speeds(p); });
    o["gradients"] = stacked<double>(2, [](const SimHandle& h, double* p) { h.gradients(p); });
    return o;
  }

  // Leader distance to the source now (m), per member.
  std::vector<double> leader_distance() const {
    std::vector<double> d;
    for (const auto& h : sims) {
      const Simulation& s = h->sim();
      d.push_back((s.world().agent(s.scenario().leader).position - s.field().source()).norm());
    }
    return d;
  }

  py::dict info() const {
    const auto dist = leader_distance();
    py::dict i;
    i["leader_distance"] = py::array_t<double>(static_cast<py::ssize_t>(dist.size()), dist.data());
    std::vector<long> contacts, steps;
    std::vector<double> gap;
    std::vector<unsigned long long> seed = seeds;
    for (const auto& h : sims) {
      contacts.push_back(h->sim().world().contacts().agent_agent_begins);
      steps.push_back(h->steps_done());
      gap.push_back(h->sim().world().min_agent_surface_gap());
    }
    i["agent_agent_contacts"] = py::array_t<long>(static_cast<py::ssize_t>(contacts.size()), contacts.data());
    i["min_surface_gap"] = py::array_t<double>(static_cast<py::ssize_t>(gap.size()), gap.data());
    i["step_index"] = py::array_t<long>(static_cast<py::ssize_t>(steps.size()), steps.data());
    i["seed"] = py::array_t<unsigned long long>(static_cast<py::ssize_t>(seed.size()), seed.data());
    return i;
  }
};

// Each member's last-step edge arrays: what = 0 the (E_b, 2) pairs, 1 mu, 2 h.
py::list edge_lists(const PyBatch& b, int what) {
  py::list l;
  for (const auto& h : b.sims) {
    const py::ssize_t e = h->edge_count();
    py::array_t<std::int32_t> ij({e, py::ssize_t{2}});
    py::array_t<double> mu(e), hh(e);
    h->edges(ij.mutable_data(), mu.mutable_data(), hh.mutable_data());
    l.append(what == 0 ? py::object(ij) : what == 1 ? py::object(mu) : py::object(hh));
  }
  return l;
}

std::vector<unsigned long long> seed_list(py::handle list, const std::string& what) {
  std::vector<unsigned long long> out;
  for (auto s : list) out.push_back(seed_arg(s, what + "[" + std::to_string(out.size()) + "]"));
  return out;
}

PyBatch make_batch(const PyScenario& scenario, py::iterable seed_values, std::optional<int> threads) {
  std::vector<unsigned long long> seeds = seed_list(seed_values, "BatchSimulation: seeds");
  if (seeds.empty()) throw py::value_error("BatchSimulation: seeds is empty, need at least one");
  PyBatch b;
  b.base = scenario;
  b.n = scenario.model->n;
  b.seeds = std::move(seeds);
  b.seed_state = b.seeds.front();
  b.sims.resize(b.seeds.size());
  const int hw = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int t = threads ? *threads : std::min(hw, static_cast<int>(b.seeds.size()));
  if (t < 1) throw py::value_error("BatchSimulation: threads = " + std::to_string(t) + ", need >= 1");
  b.pool = std::make_unique<ThreadPool>(t);
  std::vector<int> all(b.seeds.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  b.build(all);
  return b;
}

// Gymnasium's reset(seed, options): no option is defined here, so any key is refused by name.
void check_options(py::handle options) {
  if (options.is_none()) return;
  if (!py::isinstance<py::dict>(options))
    throw py::type_error("reset: options " + value_text(options) + ": need a dict or None");
  for (auto kv : py::reinterpret_borrow<py::dict>(options))
    throw py::value_error("reset: options key '" + std::string(py::str(kv.first)) + "' is not known "
                          "(BatchSimulation.reset takes no options; pass {} or None)");
}

// A seed that is one int (int, numpy integer: anything with __index__) rather than a list of seeds.
bool one_seed(py::handle seed) {
  if (py::isinstance<py::array>(seed)) return py::reinterpret_borrow<py::array>(seed).ndim() == 0;
  if (PyIndex_Check(seed.ptr()) || py::isinstance<py::str>(seed) || py::isinstance<py::bytes>(seed)) return true;
  return !py::hasattr(seed, "__iter__");  // 1.5, True, objects: seed_arg refuses them with the rule
}

py::tuple reset(PyBatch& b, py::object seed, const py::args& extra, py::object index_obj, py::object options,
                const py::kwargs& unknown) {
  no_extra_args("BatchSimulation.reset", extra, unknown, {"seed", "index", "options"}, 1);
  if (b.stepping) throw std::runtime_error("reset: this BatchSimulation is being stepped (another thread?)");
  check_options(options);
  std::vector<int> which;
  if (!index_obj.is_none()) {
    const long index = count_arg(index_obj, "reset: index", 0);
    if (index >= b.size())
      throw py::index_error("reset: index " + std::to_string(index) + " outside [0, " + std::to_string(b.size()) + ")");
    which.push_back(static_cast<int>(index));
    b.seeds[static_cast<size_t>(index)] = seed.is_none() ? next_seed(b.seed_state) : seed_arg(seed, "reset: seed");
  } else {
    for (int k = 0; k < b.size(); ++k) which.push_back(k);
    if (!seed.is_none() && one_seed(seed)) {
      // Gymnasium's vector convention: one int seeds member k with seed + k.
      const auto s0 = seed_arg(seed, "reset: seed");
      if (s0 > std::numeric_limits<std::uint64_t>::max() - (b.seeds.size() - 1))  // never wrap past 2^64 - 1
        throw ScenarioError("reset: seed = " + std::to_string(s0) + ": seed + " + std::to_string(b.seeds.size() - 1) +
                            " (the last member's) breaks the rule: " + kSeedRule);
      for (size_t k = 0; k < b.seeds.size(); ++k) b.seeds[k] = s0 + k;
      b.seed_state = s0;
    } else if (seed.is_none()) {
      for (auto& sd : b.seeds) sd = next_seed(b.seed_state);
    } else {
      const auto list = seed_list(seed, "reset: seed");
      if (static_cast<py::ssize_t>(list.size()) != b.size())
        throw py::value_error("reset: " + std::to_string(list.size()) + " seeds for " + std::to_string(b.size()) + " members");
      b.seeds = list;
      b.seed_state = list.front();
    }
  }
  b.build(which);
  return py::make_tuple(b.obs(), b.info());
}

// The leader has reached the source: the episode is over (Gymnasium's terminated), the member is frozen.
bool reached(const SimHandle& h) { return h.sim().stats().time_to_source >= 0; }

py::tuple step(PyBatch& b, py::object actions, const py::args& extra, py::object k_obj, const py::kwargs& unknown) {
  no_extra_args("BatchSimulation.step", extra, unknown, {"actions", "k"}, 1);
  const long k = count_arg(k_obj, "step: k", 0);
  if (b.stepping) throw std::runtime_error("step: this BatchSimulation is already being stepped (another thread?)");
  DoubleArray a;
  const bool have = !actions.is_none();
  if (have) a = checked_commands(actions, {b.size(), b.n, 2}, "actions");
  struct Flag {
    bool& f;
    ~Flag() { f = false; }
  } flag{b.stepping = true};
  // Rewards and the filter's intervention are summed over the steps taken, so a call of k steps returns
  // what k calls of one step return in total. A member stops at its horizon (scenario.steps) and once
  // terminated: Gymnasium's episode is over there, and a frozen member keeps its final state.
  std::vector<double> reward(static_cast<size_t>(b.size()), 0.0), cost(static_cast<size_t>(b.size()), 0.0);
  std::vector<long> active(static_cast<size_t>(b.size()), 0), taken(static_cast<size_t>(b.size()), 0),
      broken(static_cast<size_t>(b.size()), 0);
  const double* base = have ? a.data() : nullptr;
  const size_t stride = 2 * static_cast<size_t>(b.n);
  run_interruptible(k, [&](long c) {
    b.pool->parallel_for(static_cast<int>(b.size()), [&](int m) {
      SimHandle& h = *b.sims[static_cast<size_t>(m)];
      const auto span = base ? std::span<const double>(base + static_cast<size_t>(m) * stride, stride) : std::span<const double>{};
      for (long q = 0; q < c && !h.sim().done() && !reached(h); ++q) {
        h.step(1, span);
        const Simulation& s = h.sim();
        reward[static_cast<size_t>(m)] -= (s.world().agent(s.scenario().leader).position - s.field().source()).norm();
        for (const AgentData& ad : s.data().agents) {
          const double da = ad.a_cmd - ad.a_nom, dw = ad.omega_cmd - ad.omega_nom;
          cost[static_cast<size_t>(m)] += da * da + dw * dw;
          active[static_cast<size_t>(m)] += ad.qp_active > 0 ? 1 : 0;
          broken[static_cast<size_t>(m)] += ad.certificate ? 0 : 1;
        }
        ++taken[static_cast<size_t>(m)];
      }
    });
  });
  py::array_t<bool> terminated(b.size()), truncated(b.size());
  for (py::ssize_t m = 0; m < b.size(); ++m) {
    const SimHandle& h = *b.sims[static_cast<size_t>(m)];
    terminated.mutable_data()[m] = reached(h);
    truncated.mutable_data()[m] = !reached(h) && h.sim().done();
  }
  py::dict info = b.info();
  info["filter_cost"] = py::array_t<double>(b.size(), cost.data());
  info["filter_active"] = py::array_t<long>(b.size(), active.data());
  info["certificate_broken"] = py::array_t<long>(b.size(), broken.data());
  info["steps_taken"] = py::array_t<long>(b.size(), taken.data());
  return py::make_tuple(b.obs(), py::array_t<double>(b.size(), reward.data()), terminated, truncated, info);
}

}  // namespace

void bind_batch(py::module_& m) {
  py::class_<PyBatch>(m, "BatchSimulation", R"doc(
B independent simulations of one scenario with different seeds, stepped together in C++ on a
thread pool (the GIL is released). Member b equals Simulation(scenario.with_seed(seeds[b])) step for
step. Arrays are stacked: (B, n, 2), (B, n).

reset() and step() follow Gymnasium's conventions without importing it:
  obs, info = batch.reset(seed=None)
  obs, reward, terminated, truncated, info = batch.step(actions)
obs = {"positions": (B, n, 2) m, "headings": (B, n) rad, "speeds": (B, n) m/s,
       "gradients": (B, n, 2) signal/m}, the bodies now; reward (B,) = -(leader's distance to the
source, m) summed over the steps of the call; terminated (B,) bool = the leader has reached the source; truncated (B,) bool = the
scenario's steps are used up without it. Members are not reset automatically.)doc")
      .def(py::init(&make_batch), py::arg("scenario"), py::kw_only(), py::arg("seeds"), py::arg("threads") = py::none(),
           "scenario: a Scenario; seeds: one seed per member (B = len(seeds)); threads: pool size "
           "(default min(B, cores)).")
      .def("__len__", &PyBatch::size, "B, the number of members")
      .def_property_readonly("size", &PyBatch::size, "B, the number of members")
      .def_property_readonly("n", [](const PyBatch& b) { return b.n; }, "agents per member")
      .def_property_readonly("threads", [](const PyBatch& b) { return b.pool->threads(); }, "worker threads of the pool")
      .def_property_readonly("seeds", [](const PyBatch& b) { return b.seeds; }, "each member's seed now (list of B ints)")
      .def_property_readonly("edges", [](const PyBatch& b) { return edge_lists(b, 0); },
        "list of B (E_b, 2) int32: each member's last-step directed edges (i, j) (Simulation.edges)")
      .def_property_readonly("mu", [](const PyBatch& b) { return edge_lists(b, 1); },
        "list of B (E_b,) signal/m: the measured mu_ij per directed edge, in the order of edges (Simulation.mu)")
      .def_property_readonly("h", [](const PyBatch& b) { return edge_lists(b, 2); },
        "list of B (E_b,): the ZCBF value h_ij per directed edge, in the order of edges")
      .def_property_readonly("filter_active", [](const PyBatch& b) {
        return b.stacked<std::int32_t>(1, [](const SimHandle& h, std::int32_t* p) { h.filter_active(p); }); },
        "(B, n) int32 last step's binding constraint rows per agent (0: the filter left the command alone)")
      .def("reset", &reset, py::arg("seed") = py::none(), py::kw_only(), py::arg("index") = py::none(),
           py::arg("options") = py::none(), R"doc(
Rebuild members from the scenario: all of them, or only member `index`. seed: None draws a fresh
seed for each rebuilt member from the batch's own generator (SplitMix64, re-started by each explicit
seed: new episodes, reproducibly; Gymnasium's rule); an int gives member k seed + k (with index:
that member gets the int); a list gives one seed per member. Seeds follow the one seed rule (ints
in [0, 2^64 - 1], numpy integers included; anything else, e.g. 1.5, raises ScenarioError). options:
Gymnasium's argument; None or {} (no option is defined: any key is a ValueError naming it). `seeds`
shows the seeds in use. Returns (obs, info).)doc")
      .def("step", &step, py::arg("actions") = py::none(), py::kw_only(), py::arg("k") = 1, R"doc(
Advance every member k steps. A member stops at its horizon (scenario.steps) and once terminated: it
is frozen (its state stays, it takes no more steps, steps_taken 0 and reward 0 from then on) and keeps
reporting terminated until it is reset. actions: (B, n, 2)
float64 (v m/s, omega rad/s) replacing the paper's nominal laws in every member for each of the k
steps (the scenario's safety filter still applies), or None for the paper's laws. Returns (obs,
reward, terminated, truncated, info). reward (B,) is summed over the steps taken, -(leader's distance
to the source, m) after each, so it does not depend on how the steps are split into calls; info adds
'filter_cost' (B,) = sum over those steps and agents of (a - a_nom)^2 + (omega - omega_nom)^2 (the
filter's intervention, a safe-RL cost; 0 with the filter off), 'filter_active' (B,) agent-steps with
a binding constraint row, 'certificate_broken' (B,) agent-steps whose certificate did not hold
(Simulation.certificate_holds False: slack used, fallback, an edge out of its band; every agent-step
with the filter off), 'steps_taken' (B,). Ctrl-C raises KeyboardInterrupt with every member at
the same step boundary.)doc")
      .def_property_readonly("positions", [](const PyBatch& b) {
        return b.stacked<double>(2, [](const SimHandle& h, double* p) { h.positions(p); }); }, "(B, n, 2) m")
      .def_property_readonly("headings", [](const PyBatch& b) {
        return b.stacked<double>(1, [](const SimHandle& h, double* p) { h.headings(p); }); }, "(B, n) rad")
      .def_property_readonly("speeds", [](const PyBatch& b) {
        return b.stacked<double>(1, [](const SimHandle& h, double* p) { h.speeds(p); }); }, "(B, n) m/s")
      .def_property_readonly("gradients", [](const PyBatch& b) {
        return b.stacked<double>(2, [](const SimHandle& h, double* p) { h.gradients(p); }); }, "(B, n, 2) signal/m")
      .def_property_readonly("nominal_commands", [](const PyBatch& b) {
        return b.stacked<double>(2, [](const SimHandle& h, double* p) { h.nominal_commands(p); }); },
        "(B, n, 2) last step's (v m/s, omega rad/s)")
      .def_property_readonly("filtered_commands", [](const PyBatch& b) {
        return b.stacked<double>(2, [](const SimHandle& h, double* p) { h.filtered_commands(p); }); },
        "(B, n, 2) last step's applied (a m/s^2, omega rad/s)")
      .def_property_readonly("filter_status", [](const PyBatch& b) {
        return b.stacked<std::int32_t>(1, [](const SimHandle& h, std::int32_t* p) { h.filter_status(p); }); },
        "(B, n) int32 last step's QP status")
      .def("summaries", [](PyBatch& b) {
        py::list l;
        for (auto& h : b.sims) l.append(from_json(h->summary()));
        return l; }, "summary.json of each member's run so far (list of B dicts)");
}

}  // namespace flockbox::python
