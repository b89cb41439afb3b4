// The cost of one Simulation::step() (docs/benchmarks.md), every figure measured in this one process:
// for each n (bench_scene: velocity mode, dynamic graph with mean degree ≈ 6, dt = 0.01 s)
//   (a) the full step with filter "off", "paper" and "flockbox", and each of its stages
//       (Simulation::set_stage_timing: sense, graph, nominal, filter = safety update + bookkeeping, ...),
//   (b) a bare Box2D step of the same bodies (BareBox2dScene: velocities re-set, b2World::Step, nothing else),
//   (c) the gradient-space graph build alone (ProximityGraphBuilder on each step's measured ∇J), for the
//       CGAL box-intersection reference and the uniform grid,
// and the ratios to (b). Optionally (--threads T) the flockbox step again on T threads, in wall time.
//
// The trace-only filter terms are filled on every record_every-th step, as in `flockbox run` with the trace on.
// Method: CPU time of this thread (CLOCK_THREAD_CPUTIME_ID: the machine is shared, so wall time is not
// trustworthy), every call timed, over a steady-state window of W steps after a warm-up of U steps (the
// first steps of a scene are cheaper: the filters are not yet active). Means over the window are what
// throughput is; medians and p90 are printed beside them.
//
// Usage: bench_step [--n N]... [--warmup U] [--window W] [--threads T] [--profile off|paper|flockbox|flockbox:delay N]
// Lines starting "README-ROW " are the README's performance rows (scripts/bench_table.sh).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>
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

double clock_s(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double cpu_now() { return clock_s(CLOCK_THREAD_CPUTIME_ID); }
double wall_now() { return clock_s(CLOCK_MONOTONIC); }

struct Stats {
  double mean = 0, median = 0, p90 = 0;
  long samples = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  std::sort(v.begin(), v.end());
  s.mean = sum / static_cast<double>(v.size());
  s.median = v[v.size() / 2];
  s.p90 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(v.size())))];
  s.samples = static_cast<long>(v.size());
  return s;
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

Scenario load(int n, const char* filter, const nlohmann::json& extra = nlohmann::json::object()) {
  // Many steps so that done() never ends the benchmark.
  nlohmann::json doc = bench_scene(n, filter, 10000000);
  for (auto it = extra.begin(); it != extra.end(); ++it) doc[it.key()] = it.value();
  return load_scenario(doc, doc["name"].get<std::string>());
}

struct ModeResult {
  const char* filter = "";
  Stats step;                       // full step, s
  Simulation::StageTimes stages;    // summed over the window
  Stats graph_cgal, graph_grid;     // builder alone on this window's ∇J, s
  double mean_degree = 0;
};

struct Window {
  int warmup = 0, window = 0;
};

ModeResult measure_mode(const Scenario& s, const char* filter, const Window& w) {
  ModeResult r;
  r.filter = filter;
  Simulation sim(s);
  sim.set_trace_terms_every(s.record_every);  // as `flockbox run` with the trace on
  for (int k = 0; k < w.warmup; ++k) sim.step();
  sim.reset_stage_times();
  sim.set_stage_timing(true);
  ProximityGraphBuilder cgal(ProximityMethod::BoxIntersection), grid(ProximityMethod::UniformGrid);
  std::vector<Vec2> g(static_cast<std::size_t>(s.n));
  std::vector<Edge> edges;
  std::vector<double> t_step, t_cgal, t_grid;
  double degree_sum = 0;
  for (int k = 0; k < w.window; ++k) {
    const double t0 = cpu_now();
    sim.step();
    t_step.push_back(cpu_now() - t0);
    for (int i = 0; i < s.n; ++i) g[i] = sim.data().agents[i].grad;
    double a = cpu_now();
    cgal.build(g, s.r, edges);
    t_cgal.push_back(cpu_now() - a);
    a = cpu_now();
    grid.build(g, s.r, edges);
    t_grid.push_back(cpu_now() - a);
    degree_sum += 2.0 * static_cast<double>(edges.size()) / s.n;
  }
  r.step = stats_of(t_step);
  r.stages = sim.stage_times();
  r.graph_cgal = stats_of(t_cgal);
  r.graph_grid = stats_of(t_grid);
  r.mean_degree = degree_sum / w.window;
  return r;
}

Stats measure_bare(const Scenario& s, const Window& w) {
  // The same bodies as Simulation builds them (world defs as in simulation.cpp), moving at a typical
  // speed so that the broad phase works as in the full run.
  WorldDef wd = s.world;
  std::vector<AgentBodyDef> bodies;
  for (const auto& st : s.initial) {
    AgentBodyDef b = DefaultAgentBodyDef();
    b.position = st.p;
    b.theta = st.theta;
    b.radius = s.radius;
    b.density = s.density;
    b.v0 = 0.3;
    bodies.push_back(b);
  }
  BareBox2dScene bare(wd, bodies, s.obstacles, s.arena);
  for (int k = 0; k < w.warmup; ++k) bare.step(s.dt);
  std::vector<double> t;
  for (int k = 0; k < w.window; ++k) {
    const double t0 = cpu_now();
    bare.step(s.dt);
    t.push_back(cpu_now() - t0);
  }
  return stats_of(t);
}

// The flockbox step on `threads` threads: wall time per step (the workers' CPU is not this thread's) and
// the process's CPU time per step (all threads: what the parallel version costs in total).
struct ThreadRun {
  Stats wall;
  double process_cpu = 0;  // s per step
};
ThreadRun measure_threads(const Scenario& s, int threads, const Window& w) {
  Simulation sim(s);
  sim.set_threads(threads);
  sim.set_trace_terms_every(s.record_every);
  for (int k = 0; k < w.warmup; ++k) sim.step();
  std::vector<double> t;
  const double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
  for (int k = 0; k < w.window; ++k) {
    const double t0 = wall_now();
    sim.step();
    t.push_back(wall_now() - t0);
  }
  ThreadRun r;
  r.process_cpu = (clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0) / w.window;
  r.wall = stats_of(t);
  return r;
}

struct SizeResult {
  int n = 0;
  Window w;
  Stats bare;
  ModeResult modes[3];
  ModeResult robust[2];  // flockbox with the robust margins: bounded noise (ideal radio); a 2-step radio delay
  double load_s = 0;
  int threads = 1;
  ThreadRun run1, runT;  // flockbox step, 1 and T threads
};

Window default_window(int n, int warmup, int window) {
  Window w;
  w.window = window > 0 ? window : std::clamp(400000 / n, 40, 400);
  w.warmup = warmup >= 0 ? warmup : std::max(50, w.window / 4);
  return w;
}

SizeResult measure(int n, const Window& w, int threads) {
  SizeResult R;
  R.n = n;
  R.w = w;
  const char* filters[3] = {"off", "paper", "flockbox"};
  Scenario sc[3] = {};
  const double t0 = cpu_now();
  for (int f = 0; f < 3; ++f) sc[f] = load(n, filters[f]);
  R.load_s = (cpu_now() - t0) / 3.0;
  R.bare = measure_bare(sc[0], w);
  for (int f = 0; f < 3; ++f) {
    std::fprintf(stderr, "  n = %d, %s ...\n", n, filters[f]);
    R.modes[f] = measure_mode(sc[f], filters[f], w);
  }
  {  // the robust margins' cost beside the exact filter (docs/safety.md §Robust margins)
    const double d_r = sc[2].safety.d_r;
    const Scenario noisy = load(n, "flockbox", {{"sensing", {{"noise_bound", 0.02 * d_r}}}});
    const Scenario late = load(n, "flockbox", {{"comm", {{"delay_steps", 2}}}});
    std::fprintf(stderr, "  n = %d, flockbox robust (noise, delay) ...\n", n);
    R.robust[0] = measure_mode(noisy, "flockbox, noise 2 % d_r", w);
    R.robust[1] = measure_mode(late, "flockbox, delay 2 steps", w);
  }
  R.threads = threads;
  if (threads > 1) {
    std::fprintf(stderr, "  n = %d, flockbox, 1 and %d threads (wall) ...\n", n, threads);
    R.run1 = measure_threads(sc[2], 1, w);
    R.runT = measure_threads(sc[2], threads, w);
  }
  return R;
}

double ms(double s) { return 1e3 * s; }

void print(const std::vector<SizeResult>& rows) {
  std::printf("\nper step, CPU time of the stepping thread, mean over the window (ms); x bare = / bare Box2D step\n\n");
  std::printf("| n | warm-up + window | filter | full step | median | p90 | x bare | agent-steps/s | sense | graph stage | "
              "nominal | filter: safety update | filter: bookkeeping | actuate | physics | record | graph build "
              "CGAL | graph build grid |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const SizeResult& R : rows) {
    std::printf("| %d | %d + %d | bare Box2D | %.4f | %.4f | %.4f | 1.00 | %.3g | | | | | | | | | | |\n", R.n, R.w.warmup,
                R.w.window, ms(R.bare.mean), ms(R.bare.median), ms(R.bare.p90), R.n / R.bare.mean);
    for (const ModeResult& m : R.modes) {
      const auto& T = m.stages;
      const double k = 1e3 / static_cast<double>(std::max(1L, T.steps));
      std::printf("| %d | %d + %d | %s | %.4f | %.4f | %.4f | %.2f | %.3g | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | "
                  "%.4f | %.4f | %.4f |\n",
                  R.n, R.w.warmup, R.w.window, m.filter, ms(m.step.mean), ms(m.step.median), ms(m.step.p90),
                  m.step.mean / R.bare.mean, R.n / m.step.mean, k * T.sense, k * T.graph, k * T.nominal,
                  k * T.safety_update, k * (T.filter - T.safety_update), k * T.actuate, k * T.physics, k * T.record,
                  ms(m.graph_cgal.mean), ms(m.graph_grid.mean));
    }
  }
  std::printf("\nratios to the bare Box2D step (means over the window)\n\n");
  std::printf("| n | bare (ms) | off | paper | flockbox | paper filter alone | flockbox filter alone | graph stage | "
              "graph build CGAL | graph build grid | paper filter + graph | flockbox filter + graph | mean degree | "
              "scene load CPU (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const SizeResult& R : rows) {
    const double b = R.bare.mean;
    auto per = [&](const ModeResult& m, double x) { return x / static_cast<double>(std::max(1L, m.stages.steps)) / b; };
    const ModeResult &off = R.modes[0], &pa = R.modes[1], &fb = R.modes[2];
    std::printf("| %d | %.4f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", R.n,
                ms(b), off.step.mean / b, pa.step.mean / b, fb.step.mean / b, per(pa, pa.stages.safety_update),
                per(fb, fb.stages.safety_update), per(fb, fb.stages.graph), fb.graph_cgal.mean / b,
                fb.graph_grid.mean / b, per(pa, pa.stages.safety_update + pa.stages.graph),
                per(fb, fb.stages.safety_update + fb.stages.graph), fb.mean_degree, R.load_s);
  }
  std::printf("\nrobust margins: the flockbox safety update per agent-step (CPU, us) beside the exact filter, same scene\n\n"
              "| n | exact | noise 2 %% d_r (robust, ideal radio) | x exact | delay 2 steps (one-sided rows) | x exact |\n"
              "|---|---|---|---|---|---|\n");
  for (const SizeResult& R : rows) {
    auto us = [&](const ModeResult& m) {
      return 1e6 * m.stages.safety_update / static_cast<double>(std::max(1L, m.stages.steps)) / R.n;
    };
    const double ex = us(R.modes[2]), no = us(R.robust[0]), de = us(R.robust[1]);
    std::printf("| %d | %.3f | %.3f | %.2f | %.3f | %.2f |\n", R.n, ex, no, no / ex, de, de / ex);
  }
  bool any_threads = false;
  for (const SizeResult& R : rows) any_threads = any_threads || R.threads > 1;
  if (any_threads) {
    std::printf("\nflockbox step on threads, WALL time per step (ms; shared machine: noisy) and process CPU per step "
                "(all threads)\n\n| n | threads | wall, 1 thread | wall, T threads | speed-up | CPU, 1 thread | CPU, T "
                "threads |\n|---|---|---|---|---|---|---|\n");
    for (const SizeResult& R : rows)
      if (R.threads > 1)
        std::printf("| %d | %d | %.3f | %.3f | %.2f | %.3f | %.3f |\n", R.n, R.threads, ms(R.run1.wall.mean),
                    ms(R.runT.wall.mean), R.run1.wall.mean / R.runT.wall.mean, ms(R.run1.process_cpu),
                    ms(R.runT.process_cpu));
  }

  // The README's rows (scripts/bench_table.sh replaces the rows with the same first cell).
  for (const SizeResult& R : rows) {
    const double b = R.bare.mean;
    const ModeResult &off = R.modes[0], &pa = R.modes[1], &fb = R.modes[2];
    auto per = [&](const ModeResult& m, double x) { return x / static_cast<double>(std::max(1L, m.stages.steps)) / b; };
    const double worst = std::max({off.step.mean, pa.step.mean, fb.step.mean}) / b;
    const double fb_rate = R.n / fb.step.mean;
    if (R.n == 1000) {
      std::printf("README-ROW | `bench_step`, n = 1000, full step / bare Box2D step (%.3f ms), CPU, %d steps after %d "
                  "warm-up | off %.1fx, paper %.1fx, flockbox %.1fx (flockbox %.2g agent-steps/s) | <= 2.5x (1e6 "
                  "agent-steps/s) | %s |\n",
                  ms(b), R.w.window, R.w.warmup, off.step.mean / b, pa.step.mean / b, fb.step.mean / b, fb_rate,
                  worst <= 2.5 ? "met" : "missed");
      const double pf = per(pa, pa.stages.safety_update + pa.stages.graph);
      const double ff = per(fb, fb.stages.safety_update + fb.stages.graph);
      std::printf("README-ROW | `bench_step`, n = 1000, filter alone (every call) and filter + graph / bare | paper "
                  "%.2fx, flockbox %.2fx; + graph: paper %.2fx, flockbox %.2fx | filter + graph <= 1x | %s |\n",
                  per(pa, pa.stages.safety_update), per(fb, fb.stages.safety_update), pf, ff,
                  std::max(pf, ff) <= 1.0 ? "met" : "missed");
    }
    if (R.n == 10000) {
      std::printf("README-ROW | `bench_step`, n = 10 000, flockbox, one thread | %.1f steps/s (%.2g agent-steps/s, "
                  "%.1fx bare) | >= 100 steps/s | %s |\n",
                  1.0 / fb.step.mean, fb_rate, fb.step.mean / b, 1.0 / fb.step.mean >= 100 ? "met" : "missed");
      if (R.threads > 1)
        std::printf("README-ROW | `bench_step --threads %d`, n = 10 000, flockbox step, wall time | %.2fx on %d threads "
                    "(%.1f -> %.1f ms; shared machine) | >= 1.8x on 2 cores | %s |\n",
                    R.threads, R.run1.wall.mean / R.runT.wall.mean, R.threads, ms(R.run1.wall.mean),
                    ms(R.runT.wall.mean), R.run1.wall.mean / R.runT.wall.mean >= 1.8 ? "met" : "missed");
    }
  }
}

// --profile FILTER N: step that one configuration for ~5 s and exit (for perf record / callgrind).
// "flockbox:delay": the flockbox filter under a 2-step radio delay (the one-sided rows).
int profile(const char* filter, int n) {
  const bool late = !std::strcmp(filter, "flockbox:delay");
  const Scenario s = late ? load(n, "flockbox", {{"comm", {{"delay_steps", 2}}}}) : load(n, filter);
  Simulation sim(s);
  const double t0 = cpu_now();
  long k = 0;
  while (cpu_now() - t0 < 5.0) {
    sim.step();
    ++k;
  }
  std::printf("profile %s n = %d: %ld steps, %.3f ms/step (CPU)\n", filter, n, k, 1e3 * (cpu_now() - t0) / k);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && !std::strcmp(argv[1], "--profile")) return profile(argv[2], std::atoi(argv[3]));
  std::vector<int> sizes;
  int warmup = -1, window = 0, threads = 1;
  for (int a = 1; a < argc; ++a) {
    auto next = [&]() -> int {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[a]);
        std::exit(2);
      }
      return std::atoi(argv[++a]);
    };
    if (!std::strcmp(argv[a], "--n")) sizes.push_back(next());
    else if (!std::strcmp(argv[a], "--warmup")) warmup = next();
    else if (!std::strcmp(argv[a], "--window")) window = next();
    else if (!std::strcmp(argv[a], "--threads")) threads = next();
    else {
      std::fprintf(stderr, "usage: %s [--n N]... [--warmup U] [--window W] [--threads T] | --profile FILTER N\n", argv[0]);
      return 2;
    }
  }
  if (sizes.empty()) sizes = {1000, 10000};
  if (threads < 1 || window < 0) {
    std::fprintf(stderr, "bench_step: --threads >= 1 and --window >= 1\n");
    return 2;
  }
  const std::string load_before = load_average();
  std::vector<SizeResult> rows;
  for (int n : sizes) {
    std::fprintf(stderr, "measuring n = %d ...\n", n);
    rows.push_back(measure(n, default_window(n, warmup, window), threads));
  }
  std::printf("bench_step: CPU time (CLOCK_THREAD_CPUTIME_ID), every step of a window after a warm-up; velocity mode, "
              "dt = 0.01 s, mean degree ~6; %u hardware threads, load average %s before, %s after\n",
              std::thread::hardware_concurrency(), load_before.c_str(), load_average().c_str());
  print(rows);
  return 0;
}
