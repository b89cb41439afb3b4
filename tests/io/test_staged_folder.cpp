#include "io/staged_folder.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "io/atomic_file.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {

pid_t dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  ::waitpid(p, nullptr, 0);
  return p;
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

bool complete(const fs::path& p) { return fs::exists(p / "done"); }

int entries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += !e.path().empty();
  return n;
}

}  // namespace

TEST(StagedFolder, CommitReplacesAndAnUncommittedFolderLeavesNoTrace) {
  const auto base = fbtest::scratch_dir("staged");
  const auto final_dir = base / "run";
  {
    StagedFolder f(final_dir);
    put(f.path() / "a.txt", "first");
    EXPECT_EQ(f.path().parent_path(), base);
    f.commit();
  }
  EXPECT_EQ(read_file(final_dir / "a.txt"), "first");
  {
    StagedFolder f(final_dir);
    put(f.path() / "b.txt", "second");
  }  // not committed: as if the run failed
  EXPECT_EQ(read_file(final_dir / "a.txt"), "first");
  EXPECT_EQ(entries(base), 1);
  {
    StagedFolder f(final_dir / "");  // a trailing slash names the same folder
    put(f.path() / "b.txt", "second");
    f.commit();
  }
  EXPECT_FALSE(fs::exists(final_dir / "a.txt"));
  EXPECT_EQ(read_file(final_dir / "b.txt"), "second");
  EXPECT_EQ(entries(base), 1);
}

// A crash between commit()'s two renames leaves no final folder, the previous one as .old and the
// complete new one as .tmp: recovery puts the new one in place and removes the rest.
TEST(StagedFolder, RecoveryAfterACrashBetweenTheRenames) {
  const auto base = fbtest::scratch_dir("staged_crash");
  const auto final_dir = base / "run";
  const std::string pid = std::to_string(dead_pid());
  put(base / (".run.old-" + pid + "-AAAAAA") / "done", "old");
  put(base / (".run.tmp-" + pid + "-BBBBBB") / "done", "new");
  put(base / (".run.tmp-" + pid + "-CCCCCC") / "half", "killed mid-way");
  const std::string what = recover_staged_folder(final_dir, complete);
  EXPECT_NE(what.find("recovered"), std::string::npos) << what;
  EXPECT_EQ(read_file(final_dir / "done"), "new");
  EXPECT_EQ(entries(base), 1);
  EXPECT_EQ(recover_staged_folder(final_dir, complete), "");

  // Without a complete new folder the previous one comes back.
  fs::remove_all(final_dir);
  put(base / (".run.old-" + pid + "-DDDDDD") / "done", "old");
  put(base / (".run.tmp-" + pid + "-EEEEEE") / "half", "killed mid-way");
  recover_staged_folder(final_dir, complete);
  EXPECT_EQ(read_file(final_dir / "done"), "old");
  EXPECT_EQ(entries(base), 1);

  // A crash after the swap (before the .old was removed): the final folder stays, .old goes.
  put(base / (".run.old-" + pid + "-FFFFFF") / "done", "older");
  recover_staged_folder(final_dir, complete);
  EXPECT_EQ(read_file(final_dir / "done"), "old");
  EXPECT_EQ(entries(base), 1);

  // A live process's staging folder is not touched; neither are unrelated hidden folders.
  put(base / (".run.tmp-" + std::to_string(::getppid()) + "-GGGGGG") / "half", "being written");
  put(base / (".runner.tmp-" + pid + "-HHHHHH") / "x", "another folder's");
  EXPECT_EQ(recover_staged_folder(final_dir, complete), "");
  EXPECT_EQ(entries(base), 3);
}
