#pragma once
// Runs f(i) for every i in [0, n) on `threads` threads (OpenMP, static schedule in fixed chunks): each
// index runs on exactly one thread and writes only its own slots, so results are bit-identical for any
// thread count. Sequential without OpenMP or for threads ≤ 1. f must not throw (an exception leaving an
// OpenMP region terminates); include this header only from targets linked with OpenMP::OpenMP_CXX.
namespace flockbox {

template <class F>
void parallel_for(int n, int threads, F&& f) {
#ifdef _OPENMP
  if (threads > 1 && n > 1) {
#pragma omp parallel for num_threads(threads) schedule(static, 128)
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
#endif
  for (int i = 0; i < n; ++i) f(i);
}

}  // namespace flockbox
