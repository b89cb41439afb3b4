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

namespace flockbox {
namespace {

// Issue 34 item 9: two families at one level on one axis are pooled into one point (they drew a vertical
// segment between their two rates); levels come out in increasing order.
TEST(RobustnessFigure, FamiliesAtOneLevelArePooledIntoOnePoint) {
  const std::vector<ScorecardRow> rows = {row("a", "flockbox", 10, 10, 0), row("b", "flockbox", 10, 4, 2),
                                          row("c", "flockbox", 5, 5, 0), row("a", "paper", 10, 0, 10)};
  const std::vector<FamilyLevel> levels = {{"c", "delay", 3.0}, {"a", "delay", 1.0}, {"b", "delay", 1.0}};
  const auto pts = robustness_points(rows, levels, "delay", "flockbox", 0);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].level, 1.0);
  EXPECT_EQ(pts[0].runs, 20);
  EXPECT_EQ(pts[0].count, 14);
  EXPECT_EQ(pts[1].level, 3.0);
  EXPECT_EQ(pts[1].count, 5);
  const auto viol = robustness_points(rows, levels, "delay", "flockbox", 1);
  EXPECT_EQ(viol[0].count, 2);
  EXPECT_TRUE(robustness_points(rows, levels, "noise", "flockbox", 0).empty());
}

}  // namespace
}  // namespace flockbox
