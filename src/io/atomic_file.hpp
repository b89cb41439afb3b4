#pragma once
// Atomic outputs: write to a fresh "<path>.tmp-<random>" created with O_EXCL | O_NOFOLLOW (never an
// existing file, never through a planted symlink, a name nobody can guess in advance), flush, fsync,
// then rename over <path> (rename replaces a link at <path> itself, it does not follow it). A killed
// run never leaves a half file under the final name.
#include <filesystem>
#include <string>
#include <string_view>

namespace flockbox {

struct AtomicWriteOptions {
  bool fsync = true;           ///< false: atomic against a kill, not a power cut (frames: one fsync each was slow)
  bool create_parents = true;  ///< false: a missing folder is an error
};

/// Writes `content` to `path` atomically. Throws std::runtime_error with the path and the OS reason
/// on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content, const AtomicWriteOptions& options = {});

/// A file that lands at `path` only when commit() is called; destroyed uncommitted, it removes its
/// temporary file. For large outputs (traces) written incrementally.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Appends bytes (buffered). Throws std::runtime_error with the path and the OS reason.
  void write(std::string_view bytes);
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  void drain();
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  int fd_ = -1;
  std::string buf_;
  bool committed_ = false;
};

/// For a writer that opens its file by name (an HDF5 file, io/hdf5_table.hpp): creates the fresh empty
/// temporary "<path>.tmp-<random>" by the rule above (parents created) and returns its name.
std::filesystem::path create_temp_file(const std::filesystem::path& path);
/// fsyncs the closed temporary `tmp` and renames it over `path`; on failure removes it and throws
/// std::runtime_error with both paths and the OS reason.
void commit_temp_file(const std::filesystem::path& tmp, const std::filesystem::path& path);

std::string read_file(const std::filesystem::path& path);

}  // namespace flockbox
