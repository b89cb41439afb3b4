// Gradient-space proximity graph build time: CGAL builder (default box-intersection method, and the
// Delaunay method) vs O(n²) brute force, uniform
// points in the unit square with r chosen for mean degree ≈ 6 (n π r² = 6, boundary lowers it a bit).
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

BENCHMARK(BM_CgalBuilder)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CgalDelaunay)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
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
  std::printf("\nreal time per build (default builder = CGAL box intersection)\n");
  std::printf("%8s %14s %14s %14s %12s\n", "n", "cgal box [us]", "delaunay [us]", "brute [us]", "brute/box");
  auto get = [&](const char* prefix, int n) {
    std::string name(prefix);
    name += '/';
    name += std::to_string(n);
    const auto it = reporter.times_us.find(name);
    return it == reporter.times_us.end() ? -1.0 : it->second;
  };
  for (int n : {100, 1000, 10000}) {
    const double c = get("BM_CgalBuilder", n), d = get("BM_CgalDelaunay", n), b = get("BM_BruteForce", n);
    if (c <= 0.0 || b <= 0.0) continue;
    std::printf("%8d %14.1f %14.1f %14.1f %12.2f\n", n, c, d, b, b / c);
  }
  const auto big = reporter.times_us.find("BM_CgalBuilder/10000");
  if (big != reporter.times_us.end()) {
    const double cpu = reporter.cpu_us["BM_CgalBuilder/10000"];
    std::printf("n=10000 CGAL build: real %.3f ms (%s the 10 ms budget), CPU %.3f ms (%s)\n", big->second * 1e-3,
                big->second < 1e4 ? "within" : "OVER", cpu * 1e-3, cpu < 1e4 ? "within" : "OVER");
  }
  benchmark::Shutdown();
  return 0;
}
