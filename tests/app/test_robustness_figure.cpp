#include "app/robustness_figure.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

namespace flockbox {
namespace {

namespace fs = std::filesystem;

ScorecardRow row(const std::string& family, const std::string& filter, long runs, long success, long violated) {
  ScorecardRow r;
  r.family = family;
  r.filter = filter;
  r.runs = r.ok = runs;
  r.success = success;
  r.violated = violated;
  return r;
}

fs::path fresh_dir() {
  const fs::path d = fs::temp_directory_path() /
                     ("flockbox_robustness_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(d);
  return d;
}

TEST(RobustnessFigure, WritesOnePngWhenFamiliesHaveLevels) {
  const fs::path out = fresh_dir();
  const std::vector<ScorecardRow> rows = {row("n0", "flockbox", 10, 10, 0), row("n5", "flockbox", 10, 9, 0),
                                          row("n0", "paper", 10, 0, 10),    row("n5", "paper", 10, 0, 10),
                                          row("d2", "flockbox", 10, 4, 0),  row("d2", "paper", 10, 0, 10),
                                          row("all", "flockbox", 30, 23, 0)};
  const std::vector<FamilyLevel> levels = {{"n0", "noise", 0.0}, {"n5", "noise", 0.05}, {"d2", "delay", 2.0}};
  EXPECT_EQ(write_robustness_figure(out, rows, levels), "robustness.png");
  const fs::path png = out / "plots" / "robustness.png";
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 5000u);  // two columns of two panels with lines, not an empty canvas
  fs::remove_all(out);
}

TEST(RobustnessFigure, NothingWithoutLevels) {
  const fs::path out = fresh_dir();
  EXPECT_EQ(write_robustness_figure(out, {row("a", "flockbox", 3, 3, 0)}, {}), "");
  EXPECT_FALSE(fs::exists(out / "plots" / "robustness.png"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace flockbox
