// Gradient-space proximity graph build time: the uniform grid (default), the CGAL builders (box
// intersection, the reference, and Delaunay) and O(n²) brute force, uniform points in the unit square
// with r chosen for mean degree ≈ 6 (n π r² = 6, boundary lowers it a bit). n = 1e3 … 1e5; the
// summary prints the log-log slope of CPU time from 1e3 to 1e5 (target ≤ 1.05 for the grid).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "graph/proximity_graph.hpp"

namespace {

using namespace flockbox;

std::vector<Vec2> uniform_points(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec2> p(n);
  for (auto& q : p) q = Vec2(rng.uniform(), rng.uniform());
  return p;
}

double radius_for_degree(int n, double degree) { return std::sqrt(degree / (std::numbers::pi * n)); }

void run_builder(benchmark::State& state, ProximityMethod method) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec2> pts = uniform_points(n, 1);
  const double r = radius_for_degree(n, 6.0);
  ProximityGraphBuilder builder(method);
  std::vector<Edge> edges;
  for (auto _ : state) {
    builder.build(pts, r, edges);
    benchmark::DoNotOptimize(edges.data());
  }
  state.counters["mean_degree"] = 2.0 * static_cast<double>(edges.size()) / n;
}

void BM_Grid(benchmark::State& state) { run_builder(state, ProximityMethod::UniformGrid); }
void BM_CgalBuilder(benchmark::State& state) { run_builder(state, ProximityMethod::BoxIntersection); }
void BM_CgalDelaunay(benchmark::State& state) { run_builder(state, ProximityMethod::Delaunay); }

void BM_BruteForce(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec2> pts = uniform_points(n, 1);
  const double r = radius_for_degree(n, 6.0);
  std::vector<Edge> edges;
  for (auto _ : state) {
    brute_force_edges(pts, r, edges);
    benchmark::DoNotOptimize(edges.data());
  }
  state.counters["mean_degree"] = 2.0 * static_cast<double>(edges.size()) / n;
}

BENCHMARK(BM_Grid)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CgalBuilder)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CgalDelaunay)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BruteForce)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// Console output plus a record of real time per run (µs), for the summary below.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (run.run_type == Run::RT_Iteration && !run.error_occurred) {
        const double to_us = run.time_unit == benchmark::kMicrosecond   ? 1.0
                             : run.time_unit == benchmark::kMillisecond ? 1e3
                             : run.time_unit == benchmark::kNanosecond  ? 1e-3
                                                                        : 1e6;
        times_us[run.benchmark_name()] = run.GetAdjustedRealTime() * to_us;
        cpu_us[run.benchmark_name()] = run.GetAdjustedCPUTime() * to_us;
      }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times_us, cpu_us;  // real and CPU time per run
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nCPU time per build (default builder = uniform grid; CGAL box intersection = reference)\n");
  std::printf("%8s %12s %14s %14s %14s %10s\n", "n", "grid [us]", "cgal box [us]", "delaunay [us]", "brute [us]",
              "box/grid");
  auto get = [&](const char* prefix, int n) {
    std::string name(prefix);
    name += '/';
    name += std::to_string(n);
    const auto it = reporter.cpu_us.find(name);
    return it == reporter.cpu_us.end() ? -1.0 : it->second;
  };
  for (int n : {100, 1000, 10000, 100000}) {
    const double g = get("BM_Grid", n), c = get("BM_CgalBuilder", n), d = get("BM_CgalDelaunay", n),
                 b = get("BM_BruteForce", n);
    if (g <= 0.0 || c <= 0.0) continue;
    std::printf("%8d %12.1f %14.1f %14.1f %14.1f %10.2f\n", n, g, c, d, b, c / g);
  }
  auto slope = [&](const char* prefix) {
    const double a = get(prefix, 1000), b = get(prefix, 100000);
    return a > 0 && b > 0 ? std::log(b / a) / std::log(100.0) : -1.0;
  };
  const double sg = slope("BM_Grid"), sc = slope("BM_CgalBuilder"), sd = slope("BM_CgalDelaunay");
  std::printf("slope of CPU time, n = 1e3 -> 1e5: grid %.3f, cgal box %.3f, delaunay %.3f (target <= 1.05)\n", sg, sc, sd);
  const double g4 = get("BM_Grid", 10000), c4 = get("BM_CgalBuilder", 10000);
  if (g4 > 0 && c4 > 0 && sg > 0)
    std::printf("README-ROW | `bench_graph`: proximity graph, n = 10 000, mean degree 6, CPU | grid %.2f ms (CGAL box %.2f "
                "ms, reference); slope 1e3 -> 1e5: grid %.2f, CGAL %.2f | < 10 ms; slope <= 1.05 | %s |\n",
                g4 * 1e-3, c4 * 1e-3, sg, sc, g4 < 1e4 && sg <= 1.05 ? "met" : "missed");
  benchmark::Shutdown();
  return 0;
}
