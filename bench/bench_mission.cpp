// Mission probe (a timing-free harness, not a Google Benchmark): seeded random connected starts
// (n = 5–50, both follower laws, velocity and force actuation, rotated anisotropic quadratic and
// log-cosh fields, 40 s at dt = 0.01 s) run under one filter, and the mission outcome of each:
//   success = the leader reaches the source, the followers end flocked (max flocking error ≤ 0.25 d*)
//             with the graph connected, no contact, no step with μ ≤ d_r, no initial edge broken,
//             never disconnected.
// The time ratio divides the leader's time to source by the same leader alone with the filter off.
//
//   bench_mission [--filter flockbox] [--seeds 1:30] [--steps 4000] [--jobs 1] [--set key=value]...
// `--set` assigns a key of the scenario document (e.g. safety.liveness.band_restoring=false).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/random.hpp"
#include "field/signal_field.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace {
using flockbox::Rng;
using nlohmann::json;

struct Case {
  json doc;
  int n = 0;
  bool force = false, logcosh = false, ori_free = false;
  double d_star = 0.0;
};

Case make_case(std::uint64_t seed, const std::string& filter, long steps) {
  Rng rng(0x5AFE11E5ull ^ (seed * 0x9E3779B97F4A7C15ull));
  Case c;
  c.n = 5 + static_cast<int>(rng.index(46));  // 5..50
  c.ori_free = rng.uniform() < 0.5;
  c.force = rng.uniform() < 0.5;
  c.logcosh = rng.uniform() < 0.5;
  const double l1 = rng.uniform(0.5, 1.5);
  const double l2 = l1 * rng.uniform(0.35, 0.9);
  const double rot = rng.uniform(0.0, 180.0);
  const double beta = c.logcosh ? rng.uniform(0.2, 1.0) : 0.0;
  // log-cosh default terms w = (1, 0), s = 1 and w = (0.6, 0.8), s = 2: Σ‖w‖²/s = 1.5.
  const double A = 2.0 * l1 + 1.5 * beta;
  const double B = 2.0 * l2;
  const double radius = rng.uniform(0.05, 0.12);
  const double d_r = 2.0 * radius * A * rng.uniform(1.1, 1.6);
  c.d_star = d_r * rng.uniform(2.0, 3.0);
  const double r = c.d_star * rng.uniform(1.5, 2.5);
  const double side = std::max(1.5, 0.9 * std::sqrt(static_cast<double>(c.n)) * r / std::sqrt(A * B));
  const double ang = rng.uniform(-std::numbers::pi, std::numbers::pi);
  const double dist = rng.uniform(3.0, 7.0);
  const double cx = dist * std::cos(ang), cy = dist * std::sin(ang);
  json d;
  d["name"] = "mission_" + std::to_string(seed);
  d["seed"] = seed;
  d["dt"] = 0.01;
  d["steps"] = steps;
  d["field"] = {{"type", c.logcosh ? "log_cosh" : "quadratic"},
                {"eigenvalues", {l1, l2}},
                {"rotation_deg", rot},
                {"center", {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)}}};
  if (c.logcosh) d["field"]["beta"] = beta;
  d["agents"] = {{"count", c.n},
                 {"leader", static_cast<int>(rng.index(static_cast<std::uint64_t>(c.n)))},
                 {"radius", radius},
                 {"density", 1.0},
                 {"random",
                  {{"region", {cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2}},
                   {"min_gap", rng.uniform(0.02, 0.2)}}}};
  d["leader"] = {{"k_v", rng.uniform(0.2, 0.6)}, {"k_omega", rng.uniform(0.5, 1.5)}};
  if (c.ori_free)
    d["followers"] = {{"law", "orientation_free"}, {"d_star", c.d_star}, {"K_f", rng.uniform(1.0, 5.0)},
                      {"d_o", rng.uniform(0.05, 0.2)}};
  else
    d["followers"] = {{"law", "orientation_based"}, {"d_star", c.d_star}, {"k_fv", rng.uniform(0.2, 1.0)},
                      {"k_fomega", rng.uniform(0.5, 2.0)}};
  d["graph"] = {{"type", "dynamic"}, {"r", r}};
  d["safety"] = {{"filter", filter}, {"d_r", d_r},         {"epsilon", 0.1},    {"gamma_ref", 1.0},
                 {"a_min", -2.0},    {"a_max", 2.0},       {"omega_min", -3.0}, {"omega_max", 3.0}};
  d["actuation"] = {{"mode", c.force ? "force" : "velocity"}, {"k_a", 5.0}};
  c.doc = std::move(d);
  return c;
}

void set_key(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return;
  const std::string key = assignment.substr(0, eq), val = assignment.substr(eq + 1);
  json* at = &doc;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    at = &(*at)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (val == "true" || val == "false") *at = (val == "true");
  else {
    char* end = nullptr;
    const double x = std::strtod(val.c_str(), &end);
    if (end && *end == '\0') *at = x;
    else *at = val;
  }
}

struct Outcome {
  std::uint64_t seed = 0;
  Case c;
  bool success = false, reached = false, flocked = false, connected_end = false;
  long contacts = 0, mu_below = 0, initial_broken = 0, infeasible = 0, band_edge = 0;
  bool disconnected = false, deadlock = false, aborted = false;
  double t_source = -1, t_alone = -1, final_err = 0, leader_dist = 0;
  long deadlocks = 0, resolved = 0;
  std::string error;
};

// The leader alone with no filter: eq:SS integrated as the simulator does (velocity mode: v = v_nom;
// force mode: v' = v + k_a (v_nom − v) dt), exact unicycle arcs, no other body.
double leader_alone_time(const flockbox::Scenario& s) {
  const auto field = flockbox::make_field(s.field);
  const auto& L = s.initial[static_cast<std::size_t>(s.leader)];
  flockbox::Vec2 p = L.p;
  double th = L.theta, v = L.v;
  for (long k = 0; k < s.steps; ++k) {
    if ((p - field->source()).norm() <= s.source_tolerance) return static_cast<double>(k) * s.dt;
    const flockbox::Vec2 g = field->gradient(p);
    const flockbox::Vec2 o = flockbox::heading(th);
    const double v_nom = s.k_v * o.dot(g);
    const double w = -s.k_omega * o.dot(flockbox::perp_ccw(g));
    v = s.world.mode == flockbox::ActuationMode::kVelocity ? v_nom : v + std::clamp(s.k_a * (v_nom - v), -10.0, 10.0) * s.dt;
    const double h = 0.5 * w * s.dt;
    const double sinc = std::abs(h) < 1e-8 ? 1.0 : std::sin(h) / h;
    p += v * s.dt * sinc * flockbox::heading(th + h);
    th += w * s.dt;
  }
  return -1.0;
}

bool g_trace = false;

// One line per second: the leader's state and the edges closest to each band end.
void trace_line(const flockbox::Simulation& sim) {
  const auto& s = sim.scenario();
  const auto& d = sim.data();
  const auto& L = d.agents[static_cast<std::size_t>(s.leader)];
  double up = 0, lo = 1e9, lup = 0, llo = 1e9, fe = 0, vmax = 0;
  for (const auto& e : d.directed) {
    up = std::max(up, e.mu);
    lo = std::min(lo, e.mu);
    if (e.i == s.leader) {
      lup = std::max(lup, e.mu);
      llo = std::min(llo, e.mu);
    }
  }
  for (std::size_t i = 0; i < d.agents.size(); ++i) {
    if (static_cast<int>(i) != s.leader) fe = std::max(fe, d.agents[i].flock_err);
    vmax = std::max(vmax, std::abs(d.agents[i].v));
  }
  std::printf("  t %5.1f leader dist %6.3f v %6.3f v_nom %6.3f w %6.3f w_nom %6.3f nb %d | leader mu [%.3f %.3f] all [%.3f %.3f] "
              "band [%.3f %.3f] | flock err %.3f vmax %.3f\n",
              d.t, (L.p - sim.field().source()).norm(), L.v, L.v_nom, L.omega_cmd, L.omega_nom, L.n_neighbors, llo, lup, lo,
              up, s.safety.d_r, s.r, fe, vmax);
  std::size_t worst = 0;
  for (std::size_t i = 0; i < d.agents.size(); ++i)
    if (static_cast<int>(i) != s.leader && d.agents[i].flock_err >= d.agents[worst].flock_err) worst = i;
  const auto& F = d.agents[worst];
  std::printf("      worst follower %zu: err %.3f v %.3f v_nom %.3f a_nom %.3f a %.3f w_nom %.3f w %.3f nb %d\n", worst, F.flock_err,
              F.v, F.v_nom, F.a_nom, F.a_cmd, F.omega_nom, F.omega_cmd, F.n_neighbors);
}

Outcome run_one(std::uint64_t seed, const std::string& filter, long steps, const std::vector<std::string>& sets) {
  Outcome o;
  o.seed = seed;
  o.c = make_case(seed, filter, steps);
  for (const auto& a : sets) set_key(o.c.doc, a);
  try {
    const flockbox::Scenario s = flockbox::load_scenario(o.c.doc, o.c.doc["name"].get<std::string>());
    flockbox::Simulation sim(s);
    while (!sim.done()) {
      sim.step();
      if (g_trace && sim.data().step % 100 == 0) trace_line(sim);
    }
    const auto& st = sim.stats();
    const auto& d = sim.data();
    o.reached = st.time_to_source >= 0;
    o.t_source = st.time_to_source;
    o.final_err = st.final_flock_error;
    o.leader_dist = st.leader_final_distance;
    o.connected_end = d.connected;
    o.flocked = st.final_flock_error <= 0.25 * s.d_star && d.connected;
    o.contacts = sim.world().contacts().agent_agent_begins;
    o.mu_below = st.steps_mu_below_dr;
    o.initial_broken = st.initial_edges_broken;
    o.disconnected = !st.stayed_connected;
    o.infeasible = st.infeasible;
    o.band_edge = st.band_edge;
    o.deadlock = st.deadlock;
    o.deadlocks = st.deadlocks_detected;
    o.resolved = st.deadlocks_resolved;
    o.success = o.reached && o.flocked && o.contacts == 0 && o.mu_below == 0 && o.initial_broken == 0 && !o.disconnected;
    o.t_alone = leader_alone_time(s);
  } catch (const std::exception& e) {
    o.aborted = true;
    o.error = e.what();
  }
  return o;
}
}  // namespace

int main(int argc, char** argv) {
  std::string filter = "flockbox";
  std::uint64_t s0 = 1, s1 = 30;
  long steps = 4000;
  int jobs = 1;
  bool quiet = false;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--filter") filter = next();
    else if (a == "--seeds") {
      const std::string v = next();
      const auto c = v.find(':');
      s0 = std::stoull(v.substr(0, c));
      s1 = c == std::string::npos ? s0 : std::stoull(v.substr(c + 1));
    } else if (a == "--steps") steps = std::stol(next());
    else if (a == "--jobs") jobs = std::stoi(next());
    else if (a == "--set") sets.push_back(next());
    else if (a == "--quiet") quiet = true;
    else if (a == "--trace") g_trace = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::vector<Outcome> out(static_cast<std::size_t>(s1 - s0 + 1));
  std::atomic<std::size_t> next_i{0};
  std::mutex io;
  auto worker = [&]() {
    for (std::size_t k; (k = next_i++) < out.size();) {
      out[k] = run_one(s0 + k, filter, steps, sets);
      const Outcome& o = out[k];
      if (quiet) continue;
      std::lock_guard<std::mutex> lock(io);
      std::printf("seed %4llu n %2d %s %s %s: %s reach %d (t %.1f / alone %.1f, dist %.2f) flock %d (err %.3g / %.3g, conn %d) "
                  "contacts %ld mu<=dr %ld init_broken %ld disc %d infeas %ld band_edge %ld deadlock %d dl %ld res %ld %s\n",
                  static_cast<unsigned long long>(o.seed), o.c.n, o.c.ori_free ? "free " : "based", o.c.force ? "force" : "veloc",
                  o.c.logcosh ? "logcosh" : "quad   ", o.success ? "OK  " : "FAIL", o.reached, o.t_source, o.t_alone,
                  o.leader_dist, o.flocked, o.final_err, 0.25 * o.c.d_star, o.connected_end, o.contacts, o.mu_below,
                  o.initial_broken, o.disconnected, o.infeasible, o.band_edge, o.deadlock, o.deadlocks, o.resolved,
                  o.error.c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::max(1, jobs); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  int ok = 0, reached = 0, flocked = 0, contact = 0, below = 0, broken = 0, disc = 0, infeas = 0, bedge = 0, dead = 0,
      aborted = 0;
  long dl = 0, res = 0;
  std::vector<double> ratios;
  for (const auto& o : out) {
    ok += o.success;
    reached += o.reached;
    flocked += o.flocked;
    contact += o.contacts > 0;
    below += o.mu_below > 0;
    broken += o.initial_broken > 0;
    disc += o.disconnected;
    infeas += o.infeasible > 0;
    bedge += o.band_edge > 0;
    dead += o.deadlock;
    aborted += o.aborted;
    dl += o.deadlocks;
    res += o.resolved;
    if (o.t_alone > 0) ratios.push_back(o.t_source >= 0 ? o.t_source / o.t_alone : 1e9);
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios.empty() ? 0.0 : ratios[ratios.size() / 2];
  std::printf("SUMMARY filter %s seeds %llu:%llu: success %d/%zu reached %d flocked %d | runs with contact %d mu<=d_r %d "
              "initial-edge broken %d disconnected %d infeasible %d band_edge %d | deadlock(all still) %d | detected %ld "
              "resolved %ld | median time ratio %.3g | aborted %d\n",
              filter.c_str(), static_cast<unsigned long long>(s0), static_cast<unsigned long long>(s1), ok, out.size(),
              reached, flocked, contact, below, broken, disc, infeas, bedge, dead, dl, res, median, aborted);
  return 0;
}
