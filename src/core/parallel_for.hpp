#pragma once
// Runs f(i) for every i in [0, n) on up to `threads` threads (OpenMP). Each index runs on exactly one
// thread and writes only its own slots, so results are bit-identical for any thread count and any
// schedule; the dynamic schedule lets the thread that has a core take the work when the machine is
// shared. `grain`: the fewest indices worth a thread (a parallel region costs a fork and a join, and a
// scheduler wake-up when the cores are busy): min(threads, n / grain) threads run. Sequential without
// OpenMP. f must not throw (an exception leaving an OpenMP region terminates); include this header
// only from targets linked with OpenMP::OpenMP_CXX.
#include <algorithm>

namespace flockbox {

template <class F>
void parallel_for(int n, int threads, int grain, F&& f) {
#ifdef _OPENMP
  const int t = std::min(threads, n / std::max(1, grain));
  if (t > 1) {
    const int chunk = std::max(8, grain / 8);
#pragma omp parallel for num_threads(t) schedule(dynamic, chunk)
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
#else
  (void)threads;
  (void)grain;
#endif
  for (int i = 0; i < n; ++i) f(i);
}

}  // namespace flockbox
