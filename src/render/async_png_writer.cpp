#include "render/async_png_writer.hpp"

#include <stdexcept>
#include <utility>

namespace flockbox::render {

AsyncPngWriter::AsyncPngWriter(std::size_t depth, PngDef def) : depth_(depth), def_(def) {
  if (depth_ == 0) throw std::invalid_argument("AsyncPngWriter: depth 0 (need at least one waiting image)");
  worker_ = std::thread([this] { run(); });
}

AsyncPngWriter::~AsyncPngWriter() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void AsyncPngWriter::rethrow_locked() {
  if (error_) {
    const std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
}

void AsyncPngWriter::submit(std::string path, Image img, PngMetadata meta) {
  std::unique_lock<std::mutex> lock(m_);
  changed_.wait(lock, [this] { return jobs_.size() < depth_ || error_; });
  rethrow_locked();
  jobs_.push_back({std::move(path), std::move(img), std::move(meta)});
  lock.unlock();
  changed_.notify_all();
}

void AsyncPngWriter::finish() {
  std::unique_lock<std::mutex> lock(m_);
  changed_.wait(lock, [this] { return (jobs_.empty() && !busy_) || error_; });
  rethrow_locked();
}

void AsyncPngWriter::run() {
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    changed_.wait(lock, [this] { return !jobs_.empty() || stop_; });
    if (jobs_.empty()) return;  // stop_ and nothing left to write
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    changed_.notify_all();  // a submit() may wait for room
    std::exception_ptr err;
    try {
      write_png(job.path, job.img, job.meta, def_);
    } catch (...) {
      err = std::current_exception();
    }
    lock.lock();
    busy_ = false;
    if (err && !error_) error_ = err;
    if (err) jobs_.clear();  // the run stops at the next submit() or finish()
    changed_.notify_all();
  }
}

}  // namespace flockbox::render
