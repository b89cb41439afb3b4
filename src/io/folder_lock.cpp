#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <thread>

namespace flockbox {
namespace fs = std::filesystem;
namespace {

std::string os_error(const std::string& what, const fs::path& file) {
  return what + " '" + file.string() + "': " + std::strerror(errno);
}

std::string holder_line(const std::string& purpose) {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
  char when[32] = "?";
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  if (::gmtime_r(&now, &utc)) std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return "pid " + std::to_string(::getpid()) + " on host " + host + ": " + purpose + ", since " + when;
}

// The first line of the file behind `fd` (holder lines are short).
std::string read_line(int fd) {
  char buf[1024];
  const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
  if (n <= 0) return {};
  std::string s(buf, static_cast<std::size_t>(n));
  return s.substr(0, s.find('\n'));
}

// True when `fd` is still the file at `path` (a releasing holder may have removed it meanwhile).
bool still_at(int fd, const fs::path& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::lstat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

// "'<file>' is held by <holder>" (appended: gcc 12 warns falsely about "'" + std::string).
std::string busy_message(const fs::path& file, const std::string& holder) {
  std::string m(1, '\'');
  m += file.string();
  m += "' is held by ";
  m += holder.empty() ? "another process" : holder;
  return m;
}

}  // namespace

FolderLockBusy::FolderLockBusy(fs::path file, std::string holder)
    : std::runtime_error(busy_message(file, holder)),
      file_(std::move(file)),
      holder_(std::move(holder)) {}

FolderLock::FolderLock(const fs::path& folder, const std::string& name, Mode mode, const std::string& purpose)
    : file_(folder / name) {
  const int op = (mode == Mode::exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB;
  // A holder releasing at this moment removes the file after we opened it: then open the new one. Bounded,
  // so a file system that keeps replacing the file cannot loop us for ever.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) throw std::runtime_error(os_error("cannot create the lock file", file_));
    if (::flock(fd, op) != 0) {
      const int err = errno;
      if (err != EWOULDBLOCK) {
        ::close(fd);
        errno = err;
        throw std::runtime_error(os_error("cannot lock", file_));
      }
      const std::string holder = read_line(fd);
      const bool same = still_at(fd, file_);
      ::close(fd);
      // No line: shared holders, or a holder between its flock and its line, or one releasing: look again.
      if (same && holder.empty() && attempt < 5) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      if (same) throw FolderLockBusy(file_, holder);
      continue;
    }
    if (!still_at(fd, file_)) {
      ::close(fd);
      continue;
    }
    // The file now speaks for its exclusive holder only: a leftover line of a dead holder goes. (A holder
    // that released removed the file, and shared holders record nothing: a line here is a dead holder's.)
    stale_ = read_line(fd);
    std::string line = mode == Mode::exclusive ? holder_line(purpose) + "\n" : std::string();
    if (::ftruncate(fd, 0) != 0 ||
        (!line.empty() && ::pwrite(fd, line.data(), line.size(), 0) != static_cast<ssize_t>(line.size()))) {
      const std::string why = os_error("cannot write the lock file", file_);
      ::close(fd);
      throw std::runtime_error(why);
    }
    fd_ = fd;
    return;
  }
  throw std::runtime_error("cannot lock '" + file_.string() + "': it was replaced 100 times while being locked");
}

FolderLock::FolderLock(FolderLock&& other) noexcept
    : file_(std::move(other.file_)), stale_(std::move(other.stale_)), fd_(other.fd_) {
  other.fd_ = -1;
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  // Exclusive now (the conversion fails while another shared holder has it): nobody else holds the file,
  // and whoever opens it from here on finds it gone or replaced (still_at) and starts over.
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0 && still_at(fd_, file_)) ::unlink(file_.c_str());
  ::close(fd_);
}

std::string folder_lock_holder(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return {};
  std::string holder;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
    holder = read_line(fd);
    if (holder.empty()) holder = "another process";
  }
  ::close(fd);  // releases the test lock, if it was taken
  return holder;
}

}  // namespace flockbox
