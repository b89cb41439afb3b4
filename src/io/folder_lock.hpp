#pragma once
// A lock on a folder, held by this process until the FolderLock is destroyed: flock(2) on a lock file
// inside the folder. The kernel releases it however the holder ends (exit, exception, SIGKILL, the OOM
// killer), so a lock left by a dead process never blocks anyone: its file may remain, but the next
// FolderLock takes it over. The file records its exclusive holder for the message of whoever is refused:
//
//   <folder>/<name>   "pid 1234 on host node7: flockbox eval, since 2026-12-25T03:19:56Z"
//
// Exclusive or shared: shared holders exclude only exclusive ones (the shards of one sweep share its
// folder, a whole-folder session excludes them) and record nothing. The last holder to release removes
// the file. A flock is per open file, so two FolderLocks of one process exclude each other too; forked
// children share their parent's lock (and hold it until they exit).
#include <filesystem>
#include <stdexcept>
#include <string>

namespace flockbox {

/// Thrown by FolderLock when another holder has the lock.
class FolderLockBusy : public std::runtime_error {
 public:
  FolderLockBusy(std::filesystem::path file, std::string holder);
  const std::filesystem::path& file() const { return file_; }
  /// The holder's line ("pid … on host …: …, since …"); "" when only shared holders (which record nothing) hold it.
  const std::string& holder() const { return holder_; }

 private:
  std::filesystem::path file_;
  std::string holder_;
};

class FolderLock {
 public:
  enum class Mode { exclusive, shared };
  /// Locks <folder>/<name> (created if missing; `folder` must exist) without waiting. An exclusive holder
  /// records "pid P on host H: <purpose>, since <UTC time>" in the file. Throws FolderLockBusy when another
  /// holder has it, std::runtime_error naming the file and the OS reason when it cannot be created or locked
  /// (a link planted at the name is refused: the file is opened with O_NOFOLLOW).
  FolderLock(const std::filesystem::path& folder, const std::string& name, Mode mode, const std::string& purpose);
  /// Releases; the file is removed unless another holder still has it.
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&&) = delete;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  const std::filesystem::path& file() const { return file_; }
  /// The line an exclusive holder that died without releasing (SIGKILL, power loss) left in the file, taken
  /// over by this lock; "" when there was none.
  const std::string& stale_holder() const { return stale_; }

 private:
  std::filesystem::path file_;
  std::string stale_;
  int fd_ = -1;
};

/// The line recorded in lock file `file` when a process holds it exclusively now; "" when nobody does (no
/// file, a leftover of a dead process, or only shared holders). Tested without waiting, by flock itself.
std::string folder_lock_holder(const std::filesystem::path& file);

}  // namespace flockbox
