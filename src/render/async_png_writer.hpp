#pragma once
// Encodes and writes PNGs on one background thread, so a run's live frames are deflated while the next
// steps simulate and the next frame renders (on 2 cores the two overlap; the CPU time is the same).
// At most `depth` images wait (bounded memory); the files and their bytes are those write_png writes.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "render/image.hpp"
#include "render/png_writer.hpp"

namespace flockbox::render {

class AsyncPngWriter {
 public:
  /// Throws std::invalid_argument for depth 0.
  explicit AsyncPngWriter(std::size_t depth = 2, PngDef def = DefaultPngDef());
  /// Waits for the pending writes; an error there is dropped (call finish() to see it).
  ~AsyncPngWriter();
  AsyncPngWriter(const AsyncPngWriter&) = delete;
  AsyncPngWriter& operator=(const AsyncPngWriter&) = delete;

  /// Queues write_png(path, img, meta); blocks while `depth` images wait. Rethrows an earlier write's error.
  void submit(std::string path, Image img, PngMetadata meta);
  /// Returns when every queued image is written; rethrows the first error (std::runtime_error with the path).
  void finish();

 private:
  struct Job {
    std::string path;
    Image img;
    PngMetadata meta;
  };
  std::size_t depth_;
  PngDef def_;
  std::mutex m_;
  std::condition_variable changed_;
  std::deque<Job> jobs_;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread worker_;
  void run();
  void rethrow_locked();
};

}  // namespace flockbox::render
