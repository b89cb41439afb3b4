#pragma once
// A fixed pool of worker threads for BatchSimulation: parallel_for runs f(0..count-1), the caller
// working too, and returns when all are done. Each index is one whole, independent simulation, so
// no simulation ever runs on two threads at once (determinism, docs/ARCHITECTURE.md).
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace flockbox::python {

class ThreadPool {
 public:
  /// threads ≥ 1 (the caller counts as one); throws std::invalid_argument otherwise.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Runs f(i) for i in [0, count) on the pool; rethrows the first exception thrown by any f(i).
  void parallel_for(int count, const std::function<void(int)>& f);
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void work();        // claims indices of the current job until none are left
  void worker_loop();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int count_ = 0, next_ = 0, finished_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace flockbox::python
