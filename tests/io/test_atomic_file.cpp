#include "io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const auto dir = fbtest::scratch_dir("atomic");
  write_file_atomic(dir / "a" / "b.txt", "first");
  write_file_atomic(dir / "a" / "b.txt", "second");
  EXPECT_EQ(read_file(dir / "a" / "b.txt"), "second");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "a")) {
    ++files;
    EXPECT_EQ(e.path().filename(), "b.txt");
  }
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, UncommittedStreamLeavesNothing) {
  const auto dir = fbtest::scratch_dir("atomic2");
  {
    AtomicOutputFile f(dir / "trace.csv");
    f.write("half a trace");
  }
  EXPECT_FALSE(fs::exists(dir / "trace.csv"));
  EXPECT_TRUE(fs::is_empty(dir));
  {
    AtomicOutputFile f(dir / "trace.csv");
    f.write("whole");
    f.commit();
  }
  EXPECT_EQ(read_file(dir / "trace.csv"), "whole");
}

TEST(AtomicFile, UnwritableFolderNamesThePath) {
  const auto dir = fbtest::scratch_dir("atomic3");
  write_file_atomic(dir / "plain", "x");
  try {
    write_file_atomic(dir / "plain" / "child.txt", "y");  // parent is a file
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plain"), std::string::npos) << e.what();
  }
}

namespace {
std::vector<fs::path> entries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}
}  // namespace

// A link planted at any name the old scheme used ("<path>.tmp", "<path>.tmp.<pid>") or at the final
// name is never written through: the victim keeps its bytes (issue 24).
TEST(AtomicFile, PlantedSymlinksAreNeverWrittenThrough) {
  const auto dir = fbtest::scratch_dir("atomic_links");
  fs::create_directories(dir / "run");
  write_file_atomic(dir / "victim", "precious");
  const fs::path target = dir / "run" / "final.png";
  for (const std::string& planted : {target.string() + ".tmp", target.string() + ".tmp." + std::to_string(::getpid())})
    fs::create_symlink(dir / "victim", planted);
  fs::create_symlink(dir / "victim", target);
  write_file_atomic(target, "new bytes");
  {
    AtomicOutputFile f(dir / "run" / "final.png");
    f.write("streamed");
    f.commit();
  }
  EXPECT_EQ(read_file(dir / "victim"), "precious");
  EXPECT_FALSE(fs::is_symlink(target));
  EXPECT_EQ(read_file(target), "streamed");
}

// Temporaries have a random name (".tmp-" and 16 hex digits), different for two files of one process.
TEST(AtomicFile, TemporaryNamesAreUnpredictable) {
  const auto dir = fbtest::scratch_dir("atomic_names");
  AtomicOutputFile a(dir / "x.csv"), b(dir / "x.csv");
  const auto names = entries(dir);
  ASSERT_EQ(names.size(), 2u);
  EXPECT_NE(names[0], names[1]);
  for (const auto& n : names) {
    const std::string s = n.filename().string();
    ASSERT_EQ(s.rfind("x.csv.tmp-", 0), 0u) << s;
    EXPECT_EQ(s.size(), std::string("x.csv.tmp-").size() + 16) << s;
    EXPECT_EQ(s.find(std::to_string(::getpid())), std::string::npos) << s;
  }
}
