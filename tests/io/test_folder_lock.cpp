// FolderLock: one exclusive holder at a time (in one process or across processes), the refused one told
// who holds it (pid, host, purpose); a holder killed by SIGKILL releases at once; shared holders exclude
// only exclusive ones; the last holder removes the file; a planted link is never opened.
#include "io/folder_lock.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using flockbox::FolderLock;
using flockbox::FolderLockBusy;

namespace {

fs::path scratch(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("flockbox_lock_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string host() {
  char h[256] = {};
  ::gethostname(h, sizeof h - 1);
  return h;
}

// The holder named by a refused exclusive lock on `dir`/.lock ("" when it was not refused).
std::string refused_by(const fs::path& dir, FolderLock::Mode mode = FolderLock::Mode::exclusive) {
  try {
    FolderLock l(dir, ".lock", mode, "second");
  } catch (const FolderLockBusy& e) {
    EXPECT_EQ(e.file(), dir / ".lock");
    EXPECT_NE(std::string(e.what()).find((dir / ".lock").string()), std::string::npos) << e.what();
    return e.holder().empty() ? "(no line)" : e.holder();
  }
  return "";
}

}  // namespace

TEST(FolderLock, ASecondExclusiveHolderIsRefusedWithTheFirstOnesName) {
  const fs::path dir = scratch("excl");
  const std::string me = "pid " + std::to_string(::getpid()) + " on host " + host() + ": flockbox test, since 20";
  {
    FolderLock first(dir, ".lock", FolderLock::Mode::exclusive, "flockbox test");
    EXPECT_EQ(first.stale_holder(), "");
    EXPECT_EQ(slurp(dir / ".lock").rfind(me, 0), 0u) << slurp(dir / ".lock");
    EXPECT_EQ(refused_by(dir).rfind(me, 0), 0u) << refused_by(dir);
    EXPECT_EQ(refused_by(dir, FolderLock::Mode::shared).rfind(me, 0), 0u);
    EXPECT_EQ(flockbox::folder_lock_holder(dir / ".lock").rfind(me, 0), 0u);
    FolderLock moved(std::move(first));  // the lock goes with the object
    EXPECT_NE(refused_by(dir), "");
  }
  EXPECT_FALSE(fs::exists(dir / ".lock")) << "the last holder removes the file";
  EXPECT_EQ(flockbox::folder_lock_holder(dir / ".lock"), "");
  EXPECT_EQ(refused_by(dir), "");
  fs::remove_all(dir);
}

// Two processes started together: exactly one holds the folder, the other is refused naming it.
TEST(FolderLock, TwoProcessesStartedTogetherGetOneLock) {
  const fs::path dir = scratch("race");
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  pid_t kids[2];
  for (pid_t& k : kids) {
    k = ::fork();
    ASSERT_GE(k, 0);
    if (k == 0) {
      ::close(go[1]);
      char c;
      if (::read(go[0], &c, 1) != 1) ::_exit(9);  // both start at the same instant
      try {
        {
          FolderLock l(dir, ".lock", FolderLock::Mode::exclusive, "child");
          ::usleep(1500 * 1000);
        }
        ::_exit(0);
      } catch (const FolderLockBusy& e) {
        ::_exit(e.holder().find(": child, since") != std::string::npos ? 3 : 8);
      } catch (...) {
        ::_exit(7);
      }
    }
  }
  ::close(go[0]);
  ASSERT_EQ(::write(go[1], "gg", 2), 2);
  ::close(go[1]);
  int codes[2];
  for (int i = 0; i < 2; ++i) {
    int status = 0;
    ::waitpid(kids[i], &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    codes[i] = WEXITSTATUS(status);
  }
  EXPECT_EQ(std::min(codes[0], codes[1]), 0);
  EXPECT_EQ(std::max(codes[0], codes[1]), 3) << "the refused one names the holder";
  EXPECT_FALSE(fs::exists(dir / ".lock"));
  fs::remove_all(dir);
}

// SIGKILL leaves the file with the dead holder's line, but no lock: the next holder takes it over.
TEST(FolderLock, AKilledHolderReleasesAtOnce) {
  const fs::path dir = scratch("killed");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    FolderLock l(dir, ".lock", FolderLock::Mode::exclusive, "doomed");
    if (::write(ready[1], "x", 1) != 1) ::_exit(9);
    ::pause();
    ::_exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_EQ(refused_by(dir).rfind("pid " + std::to_string(pid) + " on host ", 0), 0u) << refused_by(dir);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(dir / ".lock"));
  EXPECT_NE(slurp(dir / ".lock").find("doomed"), std::string::npos);
  EXPECT_EQ(flockbox::folder_lock_holder(dir / ".lock"), "") << "a dead holder holds nothing";
  {
    FolderLock l(dir, ".lock", FolderLock::Mode::exclusive, "heir");
    EXPECT_EQ(l.stale_holder().rfind("pid " + std::to_string(pid) + " on host ", 0), 0u) << l.stale_holder();
    EXPECT_NE(l.stale_holder().find(": doomed, since "), std::string::npos) << l.stale_holder();
    EXPECT_EQ(slurp(dir / ".lock").find("doomed"), std::string::npos) << "the dead holder's line is replaced";
    EXPECT_NE(slurp(dir / ".lock").find("heir"), std::string::npos);
  }
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(dir);
}

TEST(FolderLock, SharedHoldersExcludeOnlyExclusiveOnes) {
  const fs::path dir = scratch("shared");
  {
    FolderLock a(dir, ".lock", FolderLock::Mode::shared, "shard a");
    FolderLock b(dir, ".lock", FolderLock::Mode::shared, "shard b");
    EXPECT_EQ(slurp(dir / ".lock"), "") << "shared holders record nothing";
    EXPECT_EQ(refused_by(dir), "(no line)");
    EXPECT_EQ(refused_by(dir, FolderLock::Mode::shared), "");
    EXPECT_EQ(flockbox::folder_lock_holder(dir / ".lock"), "");
  }
  EXPECT_FALSE(fs::exists(dir / ".lock"));
  fs::remove_all(dir);
}

TEST(FolderLock, AMissingFolderOrAPlantedLinkIsRefusedWithItsName) {
  const fs::path dir = scratch("bad");
  try {
    FolderLock l(dir / "missing", ".lock", FolderLock::Mode::exclusive, "x");
    FAIL() << "locked a missing folder";
  } catch (const FolderLockBusy&) {
    FAIL() << "busy?";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create the lock file '" + (dir / "missing" / ".lock").string() + "'"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "victim") << "precious";
  fs::create_symlink(dir / "victim", dir / ".lock");
  EXPECT_THROW(FolderLock(dir, ".lock", FolderLock::Mode::exclusive, "x"), std::runtime_error);
  EXPECT_EQ(slurp(dir / "victim"), "precious");
  fs::remove_all(dir);
}
