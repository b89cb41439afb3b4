#include "io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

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
    f.stream() << "half a trace";
  }
  EXPECT_FALSE(fs::exists(dir / "trace.csv"));
  EXPECT_TRUE(fs::is_empty(dir));
  {
    AtomicOutputFile f(dir / "trace.csv");
    f.stream() << "whole";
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
