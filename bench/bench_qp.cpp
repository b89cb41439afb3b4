// CBF-QP solve time: FastCbfQpSolver vs CgalExactQpSolver on the same realistic instances
// (c, g ~ mixed sign, α log-uniform in [0.01, 10], γ_ref = 1, box [−2,2]×[−3,3]).
// After the Google Benchmark runs, prints per-N medians and the speed-up.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <vector>

#include "safety/cgal_qp_solver.hpp"
#include "safety/fast_cbf_qp_solver.hpp"
#include "safety/qp_instances.hpp"

namespace {
using namespace flockbox;

std::vector<testing::QpInstance> make_instances(int n, int count) {
  Rng rng(1000 + static_cast<std::uint64_t>(n));
  std::vector<testing::QpInstance> v;
  for (int i = 0; i < count; ++i) v.push_back(testing::realistic_instance(rng, n));
  return v;
}

void BM_Fast(benchmark::State& st) {
  const auto inst = make_instances(static_cast<int>(st.range(0)), 1024);
  FastCbfQpSolver s;
  CbfQpSolution out;
  std::size_t i = 0;
  for (auto _ : st) {
    s.solve(inst[i++ & 1023].problem(), out);
    benchmark::DoNotOptimize(out);
  }
}
void BM_Cgal(benchmark::State& st) {
  const auto inst = make_instances(static_cast<int>(st.range(0)), 64);
  const CgalExactQpSolver s;
  CbfQpSolution out;
  std::size_t i = 0;
  for (auto _ : st) {
    s.solve(inst[i++ & 63].problem(), out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_Fast)->Arg(1)->Arg(2)->Arg(4)->Arg(6)->Arg(10)->Arg(20);
BENCHMARK(BM_Cgal)->Arg(1)->Arg(2)->Arg(4)->Arg(6)->Arg(10)->Arg(20)->Iterations(100);

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

// Per-instance medians in this thread's CPU time (the machine is shared): fast timed per instance over
// 200 repeats, CGAL once each.
void print_medians() {
  std::printf("\n%4s %14s %14s %10s\n", "N", "fast_med_us", "cgal_med_us", "speedup");
  double fast_med[21] = {}, speedup[21] = {};
  for (int n : {1, 2, 4, 6, 10, 20}) {
    const auto inst = make_instances(n, n >= 20 ? 40 : 200);
    FastCbfQpSolver fast;
    const CgalExactQpSolver cgal;
    CbfQpSolution out;
    std::vector<double> tf, tc;
    for (const auto& q : inst) {
      const CbfQpProblem p = q.problem();
      constexpr int kRep = 200;
      const double t0 = cpu_us();
      for (int r = 0; r < kRep; ++r) {
        fast.solve(p, out);
        benchmark::DoNotOptimize(out);
      }
      const double t1 = cpu_us();
      cgal.solve(p, out);
      benchmark::DoNotOptimize(out);
      const double t2 = cpu_us();
      tf.push_back((t1 - t0) / kRep);
      tc.push_back(t2 - t1);
    }
    const double mf = median(tf), mc = median(tc);
    std::printf("%4d %14.3f %14.1f %10.0f\n", n, mf, mc, mc / mf);
    fast_med[n] = mf;
    speedup[n] = mc / mf;
  }
  // The README's row (scripts/bench_table.sh).
  std::printf("README-ROW | `bench_qp`: fast QP solve, CPU, median (N_i = 1 / 6 / 20), and vs CGAL exact (Gmpzf) | %.2f / %.2f / "
              "%.2f us; %.0fx / %.0fx / %.0fx faster than CGAL (N_i = 6 / 10 / 20) | <= 0.3 us at N_i = 6, <= 1 us at 20 "
              "| %s |\n",
              fast_med[1], fast_med[6], fast_med[20], speedup[6], speedup[10], speedup[20],
              fast_med[6] <= 0.3 && fast_med[20] <= 1.0 ? "met" : "missed");
}
}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_medians();
  return 0;
}
