#pragma once
// Atomic outputs: write to "<path>.tmp.<pid>", flush, fsync, then rename over <path>. A killed run
// never leaves a half file under the final name.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace flockbox {

/// Writes `content` to `path` atomically. Creates parent folders. Throws std::runtime_error with
/// the path and the OS reason on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// A stream that lands at `path` only when commit() is called; destroyed uncommitted, it removes
/// its temporary file. For large outputs (traces) written incrementally.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::ofstream& stream() { return out_; }
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

std::string read_file(const std::filesystem::path& path);

}  // namespace flockbox
