// One run, every figure of docs/benchmarks.md: for n = 100, 1000, 10000 agents (bench_scene: velocity
// mode, dynamic graph with mean degree ≈ 6) the cost of one Simulation::step() with
//   (a) filter "off"  (sense → graph → nominal laws with the implicit fixed point → actuate → Box2D → record),
//   (b) filter "paper" (per-agent CBF-QP), (c) filter "flockbox",
//   (d) a bare Box2D step of the same bodies (BareBox2dScene: velocities re-set, b2World::Step, nothing else),
//   (e) the gradient-space graph build alone (ProximityGraphBuilder, CGAL box intersection),
// and the ratios full/bare and (filter − off)/bare.
//
// A small std::chrono harness rather than Google Benchmark: the machine is shared (2 cores, other
// builds running), so each figure is the MINIMUM over several batches of ≈ 0.25 s (the least
// disturbed batch), which is steadier than a mean. Usage: bench_step [--quick] [--n 1000] ...
// Profiling: bench_step --profile off|paper|flockbox N (steps that scene for 5 s).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "field/signal_field.hpp"
#include "graph/proximity_graph.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "world/bare_box2d_scene.hpp"
#include "world/world.hpp"

namespace {

using namespace flockbox;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Timing {
  double sec_per_step = 0.0;  // minimum over batches
  long steps = 0;             // steps timed in total
};

// Minimum over `batches` batches of the mean time of `fn()`; batch size chosen from a probe.
Timing time_it(const std::function<void()>& fn, double batch_seconds, int batches) {
  for (int i = 0; i < 2; ++i) fn();  // warm-up
  auto t0 = Clock::now();
  fn();
  const double probe = std::max(seconds(t0, Clock::now()), 1e-7);
  const long per_batch = std::max(1L, static_cast<long>(batch_seconds / probe));
  Timing t;
  t.sec_per_step = 1e300;
  for (int b = 0; b < batches; ++b) {
    t0 = Clock::now();
    for (long k = 0; k < per_batch; ++k) fn();
    t.sec_per_step = std::min(t.sec_per_step, seconds(t0, Clock::now()) / static_cast<double>(per_batch));
    t.steps += per_batch;
  }
  return t;
}

Scenario load(int n, const char* filter) {
  // Many steps so that done() never ends the benchmark.
  const nlohmann::json doc = bench_scene(n, filter, 10000000);
  return load_scenario(doc, doc["name"].get<std::string>());
}

struct Row {
  int n = 0;
  double off = 0, paper = 0, flockbox = 0, bare = 0, graph = 0;  // s per step
  double paper_filter = 0, flockbox_filter = 0;  // s per step inside the filter calls
  double load_s = 0;
  double mean_degree = 0;
};

Row measure(int n, double batch_seconds, int batches) {
  Row row;
  row.n = n;
  auto t0 = Clock::now();
  const Scenario s_off = load(n, "off");
  const Scenario s_paper = load(n, "paper");
  const Scenario s_fb = load(n, "flockbox");
  row.load_s = seconds(t0, Clock::now()) / 3.0;

  // Also the filter's own share: Simulation samples every agent's filter call (stats().qp_time_us,
  // µs); mean × n is the filter time per step (includes two steady_clock reads per agent).
  auto sim_time = [&](const Scenario& s, double* filter_s) {
    Simulation sim(s);
    const double t = time_it([&] { sim.step(); }, batch_seconds, batches).sec_per_step;
    if (filter_s) {
      const auto& q = sim.stats().qp_time_us;
      double sum = 0;
      for (float x : q) sum += x;
      *filter_s = q.empty() ? 0.0 : 1e-6 * sum / static_cast<double>(q.size()) * n;
    }
    return t;
  };
  row.off = sim_time(s_off, nullptr);
  row.paper = sim_time(s_paper, &row.paper_filter);
  row.flockbox = sim_time(s_fb, &row.flockbox_filter);

  // (d) the same bodies as Simulation builds them (world defs as in simulation.cpp), moving at a
  // typical speed so that the broad phase works as in the full run.
  WorldDef wd = DefaultWorldDef();
  wd.mode = s_off.actuation;
  wd.friction = s_off.friction;
  wd.restitution = s_off.restitution;
  wd.torque_gain = s_off.torque_gain;
  std::vector<AgentBodyDef> bodies;
  for (const auto& st : s_off.initial) {
    AgentBodyDef b = DefaultAgentBodyDef();
    b.position = st.p;
    b.theta = st.theta;
    b.radius = s_off.radius;
    b.density = s_off.density;
    b.v0 = 0.3;
    bodies.push_back(b);
  }
  {
    BareBox2dScene bare(wd, bodies, s_off.obstacles, s_off.arena);
    row.bare = time_it([&] { bare.step(s_off.dt); }, batch_seconds, batches).sec_per_step;
  }

  // (e) the graph alone on the initial gradient points.
  Simulation probe(s_off);
  std::vector<Vec2> g(n);
  for (int i = 0; i < n; ++i) g[i] = probe.field().gradient(s_off.initial[i].p);
  ProximityGraphBuilder builder;
  std::vector<Edge> edges;
  row.graph = time_it([&] { builder.build(g, s_off.r, edges); }, batch_seconds, batches).sec_per_step;
  row.mean_degree = 2.0 * static_cast<double>(edges.size()) / n;
  return row;
}

}  // namespace

// --profile FILTER N: step that one configuration for ~5 s and exit (for perf record / callgrind).
int profile(const char* filter, int n) {
  const Scenario s = load(n, filter);
  Simulation sim(s);
  const auto t0 = Clock::now();
  long k = 0;
  while (seconds(t0, Clock::now()) < 5.0) {
    sim.step();
    ++k;
  }
  std::printf("profile %s n = %d: %ld steps, %.3f ms/step\n", filter, n, k, 1e3 * seconds(t0, Clock::now()) / k);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 4 && !std::strcmp(argv[1], "--profile")) return profile(argv[2], std::atoi(argv[3]));
  std::vector<int> sizes;
  double batch_seconds = 0.25;
  int batches = 5;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--quick")) {
      batch_seconds = 0.05;
      batches = 3;
    } else if (!std::strcmp(argv[a], "--n") && a + 1 < argc) {
      sizes.push_back(std::atoi(argv[++a]));
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--n N]...\n", argv[0]);
      return 2;
    }
  }
  if (sizes.empty()) sizes = {100, 1000, 10000};

  std::vector<Row> rows;
  for (int n : sizes) {
    std::fprintf(stderr, "measuring n = %d ...\n", n);
    rows.push_back(measure(n, batch_seconds, batches));
  }
  std::printf("bench_step: min over %d batches of ~%.2f s; velocity mode, dt = 0.01 s, mean degree ~6\n\n", batches,
              batch_seconds);
  std::printf("| n | mean degree | off (steps/s) | paper (steps/s) | flockbox (steps/s) | bare Box2D (steps/s) | "
              "graph build (ms) | off/bare | paper/bare | flockbox/bare | (paper-off)/bare | (flockbox-off)/bare |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %d | %.2f | %.1f | %.1f | %.1f | %.1f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", r.n,
                r.mean_degree, 1 / r.off, 1 / r.paper, 1 / r.flockbox, 1 / r.bare, 1e3 * r.graph, r.off / r.bare,
                r.paper / r.bare, r.flockbox / r.bare, (r.paper - r.off) / r.bare, (r.flockbox - r.off) / r.bare);
  }
  std::printf("\nper step (ms):\n| n | off | paper | flockbox | bare | graph | paper filter calls | flockbox filter calls | "
              "paper filter/bare | flockbox filter/bare | scene load (s) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.2f | %.2f | %.2f |\n", r.n, 1e3 * r.off,
                1e3 * r.paper, 1e3 * r.flockbox, 1e3 * r.bare, 1e3 * r.graph, 1e3 * r.paper_filter,
                1e3 * r.flockbox_filter, r.paper_filter / r.bare, r.flockbox_filter / r.bare, r.load_s);
  std::printf("\ntargets: n = 1000 full step <= 2x bare; filter adds <= 1x bare at n = 1000; graph at n = 10000 < 10 ms\n");
  for (const Row& r : rows) {
    if (r.n == 1000) {
      std::printf("  n = 1000: off/bare %.2f, paper/bare %.2f, flockbox/bare %.2f -> %s; (paper-off)/bare %.2f, "
                  "(flockbox-off)/bare %.2f -> %s\n",
                  r.off / r.bare, r.paper / r.bare, r.flockbox / r.bare,
                  std::max({r.off, r.paper, r.flockbox}) <= 2 * r.bare ? "met" : "MISSED", (r.paper - r.off) / r.bare,
                  (r.flockbox - r.off) / r.bare,
                  std::max(r.paper, r.flockbox) - r.off <= r.bare ? "met" : "MISSED");
    }
    if (r.n == 10000)
      std::printf("  n = 10000: graph build %.3f ms -> %s\n", 1e3 * r.graph, r.graph < 0.01 ? "met" : "MISSED");
  }
  return 0;
}
