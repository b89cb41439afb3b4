#pragma once
// A folder built beside its final name and swapped in only when complete, so that whatever was
// there before survives every failure of the new one (kill, full disk, exception, interrupt).
//
//   <parent>/.<name>.tmp-<pid>-XXXXXX   the folder being built (StagedFolder::path())
//   <parent>/.<name>.old-<pid>-XXXXXX   the previous folder during the swap
//
// commit(): rename <name> -> .old, rename .tmp -> <name>, remove .old. A crash between the two
// renames leaves no <name>, the previous folder as .old and the complete new one as .tmp;
// recover_staged_folder() (run before every new run and before `render`) then moves the complete
// .tmp (or, without one, the .old) back to <name>. Siblings whose pid is still alive belong to a
// live process and are left alone; those of dead processes are removed.
#include <filesystem>
#include <functional>
#include <string>

namespace flockbox {

/// Puts <final_dir> back after a crash between commit()'s renames (`is_complete` says which .tmp
/// folders hold a finished result) and removes stale siblings of dead processes. Returns one line
/// saying what it did, or "" when there was nothing to do.
std::string recover_staged_folder(const std::filesystem::path& final_dir,
                                  const std::function<bool(const std::filesystem::path&)>& is_complete);

class StagedFolder {
 public:
  /// Creates the staging folder next to `final_dir` (parents created). Throws std::runtime_error
  /// with the OS reason when it cannot.
  explicit StagedFolder(const std::filesystem::path& final_dir);
  /// Removes the staging folder unless commit() succeeded.
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Swaps the staging folder in (see above); the previous folder is removed. Throws
  /// std::runtime_error (the previous folder back in place) when a rename fails.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

/// `p` made absolute and without a trailing separator (so that it has a file name).
std::filesystem::path normalized_folder(const std::filesystem::path& p);

}  // namespace flockbox
