#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace flockbox {
namespace {

std::string why() { return std::strerror(errno); }

void ensure_parent(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create folder '" + parent.string() + "': " + ec.message());
}

// 64 random bits as hex: a temporary's name cannot be planted in advance.
std::string random_suffix() {
  std::uint64_t r = 0;
  if (::getrandom(&r, sizeof r, 0) != static_cast<ssize_t>(sizeof r)) {
    static std::uint64_t counter = 0;  // no entropy: still unique per process; O_EXCL keeps it safe
    r = (static_cast<std::uint64_t>(::getpid()) << 32) ^ ++counter ^ reinterpret_cast<std::uintptr_t>(&r);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(r));
  return buf;
}

// Creates a new temporary beside `path`; O_EXCL fails on any existing name, a symlink included.
int create_temp(const std::filesystem::path& path, std::filesystem::path& tmp, bool create_parents = true) {
  if (create_parents) ensure_parent(path);
  for (int attempt = 0; attempt < 16; ++attempt) {
    tmp = path.string() + ".tmp-" + random_suffix();
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) break;
  }
  throw std::runtime_error("cannot create '" + tmp.string() + "': " + why());
}

void write_all(int fd, std::string_view bytes, const std::filesystem::path& tmp) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error("write failed for '" + tmp.string() + "': " + why());
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

// fsync (optional), close and rename over `path`; removes the temporary on any failure.
void finish(int fd, bool sync, const std::filesystem::path& tmp, const std::filesystem::path& path) {
  const bool synced = !sync || ::fsync(fd) == 0;
  const int e1 = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const std::string reason = std::strerror(!synced ? e1 : errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("write failed for '" + tmp.string() + "': " + reason);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = why();
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot move '" + tmp.string() + "' to '" + path.string() + "': " + reason);
  }
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::string_view content, const AtomicWriteOptions& options) {
  std::filesystem::path tmp;
  const int fd = create_temp(path, tmp, options.create_parents);
  try {
    write_all(fd, content, tmp);
  } catch (...) {
    ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  finish(fd, options.fsync, tmp, path);
}

std::filesystem::path create_temp_file(const std::filesystem::path& path) {
  std::filesystem::path tmp;
  ::close(create_temp(path, tmp));
  return tmp;
}

void commit_temp_file(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    const std::string reason = why();
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot reopen '" + tmp.string() + "': " + reason);
  }
  finish(fd, true, tmp, path);
}

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = create_temp(path_, tmp_);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) {
    ::close(fd_);
    std::remove(tmp_.c_str());
  }
}

void AtomicOutputFile::write(std::string_view bytes) {
  buf_.append(bytes);
  if (buf_.size() >= (1u << 16)) drain();
}

void AtomicOutputFile::drain() {
  write_all(fd_, buf_, tmp_);
  buf_.clear();
}

void AtomicOutputFile::commit() {
  if (committed_) return;
  drain();
  committed_ = true;  // finish() closes the descriptor and removes the temporary on failure
  finish(fd_, true, tmp_, path_);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace flockbox
