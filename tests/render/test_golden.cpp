// Golden images of small synthetic scenes. See docs/rendering.md for review and update.
#include "flockbox_source_dir.hpp"
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <numbers>

#include "render/frame.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"

using namespace flockbox;
using namespace flockbox::render;
namespace fs = std::filesystem;

namespace {

struct Tolerance {
  int max_channel_diff = 0;     ///< per channel, 0..255
  double max_bad_fraction = 0;  ///< share of pixels allowed above max_channel_diff
};

fs::path source_dir() {
  if (const char* e = std::getenv("FLOCKBOX_SOURCE_DIR"); e && *e) return e;
  return FLOCKBOX_SOURCE_DIR;
}
fs::path output_dir() {
  const char* e = std::getenv("FLOCKBOX_BINARY_DIR");
  const fs::path d = fs::path(e && *e ? e : fs::current_path().string()) / "golden_out";
  fs::create_directories(d);
  return d;
}
bool update_requested() {
  const char* e = std::getenv("FLOCKBOX_UPDATE_GOLDENS");
  return e && std::string(e) == "1";
}

Renderer& renderer() {
  static Renderer r;
  return r;
}

// Compares against tests/golden/<name>.png; on mismatch writes actual + diff and fails.
void expect_golden(const std::string& name, const Image& actual, Tolerance tol) {
  const fs::path golden = source_dir() / "tests" / "golden" / (name + ".png");
  if (update_requested()) {
    write_png(golden.string(), actual);
    std::cout << "[golden] updated " << golden << "\n";
    return;
  }
  if (!fs::exists(golden)) {
    const fs::path cand = golden.parent_path() / (name + ".candidate.png");
    write_png(cand.string(), actual);
    ADD_FAILURE() << "missing golden " << golden << "; candidate written to " << cand
                  << " (review it, then rename it or rerun with FLOCKBOX_UPDATE_GOLDENS=1)";
    return;
  }
  const Image g = read_png(golden.string());
  ASSERT_EQ(g.width, actual.width) << golden;
  ASSERT_EQ(g.height, actual.height) << golden;
  Image diff(g.width, g.height, {255, 255, 255, 255});
  std::size_t bad = 0;
  int worst = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Color a = actual.at(x, y), b = g.at(x, y);
      const int d = std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b), std::abs(a.a - b.a)});
      worst = std::max(worst, d);
      if (d > tol.max_channel_diff) {
        ++bad;
        diff.set(x, y, {255, 0, 0, 255});
      } else if (d > 0) {
        diff.set(x, y, {255, 200, 0, 255});
      } else {
        const auto l = static_cast<std::uint8_t>(200 + (a.r + a.g + a.b) / 3 * 55 / 255);  // faint context
        diff.set(x, y, {l, l, l, 255});
      }
    }
  const double frac = static_cast<double>(bad) / (static_cast<double>(g.width) * g.height);
  if (frac > tol.max_bad_fraction) {
    const fs::path out = output_dir();
    write_png((out / (name + ".actual.png")).string(), actual);
    write_png((out / (name + ".diff.png")).string(), diff);
    ADD_FAILURE() << name << ": " << bad << " pixels (" << 100.0 * frac << " %) differ by > " << tol.max_channel_diff
                  << " (worst " << worst << "); allowed " << 100.0 * tol.max_bad_fraction << " %\n  actual: "
                  << (out / (name + ".actual.png")) << "\n  diff:   " << (out / (name + ".diff.png"))
                  << "\n  golden: " << golden;
  }
}

FrameData flock(int n) {
  FrameData f;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    const Vec2 p(4.0 + 1.2 * std::cos(a), 3.0 + 1.2 * std::sin(a));
    f.positions.push_back(p);
    f.headings.push_back(a + 0.3);
    f.roles.push_back(i == 0 ? AgentRole::Leader : AgentRole::Follower);
    f.initial_positions.push_back(p - Vec2(2.5, 1.5) + 0.3 * Vec2(std::cos(3 * a), std::sin(2 * a)));
    std::vector<Vec2> t;
    for (int k = 0; k <= 40; ++k) {
      const double s = k / 40.0;
      t.push_back(f.initial_positions.back() * (1 - s) + p * s + Vec2(0.0, 0.4 * std::sin(std::numbers::pi * s)));
    }
    f.trails.push_back(t);
    f.gradient_arrows.push_back(0.4 * Vec2(std::cos(a + 2.0), std::sin(a + 2.0)));
  }
  for (int i = 0; i < n; ++i) f.edges.push_back({i, (i + 1) % n, i == 2});
  f.edges.push_back({0, n / 2, false});
  f.radii = {0.2};
  f.time = 12.5;
  return f;
}

}  // namespace

TEST(Golden, FrameWithObstacles) {
  FrameData f = flock(7);
  f.obstacle_polygons.push_back({{6.0, 0.5}, {7.2, 0.5}, {7.2, 1.7}, {6.0, 1.7}});
  f.obstacle_polygons.push_back({{0.5, 3.5}, {2.0, 3.5}, {2.0, 4.0}, {1.0, 4.0}, {1.0, 5.0}, {0.5, 5.0}});  // L-shaped
  f.obstacle_circles.push_back({{6.8, 4.6}, 0.5});
  f.source = Vec2(7.5, 5.5);
  f.title = "obstacles";
  const Image img = renderer().render(build_frame_scene(f, 640, 440));
  expect_golden("frame_obstacles", img, {24, 0.002});
}

TEST(Golden, FrameWithHeatMap) {
  FrameData f = flock(5);
  f.gradient_arrows.clear();
  f.source = Vec2(6.0, 4.5);
  FieldGrid g;
  g.rect = {{-1.0, -1.0}, {9.0, 7.0}};
  g.nx = 50;
  g.ny = 40;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = -1.0 + (i + 0.5) * 0.2 - 6.0, y = -1.0 + (j + 0.5) * 0.2 - 4.5;
      g.values.push_back(static_cast<float>(std::log(std::cosh(0.6 * x)) + 0.5 * std::log(std::cosh(0.9 * y))));
    }
  f.field = g;
  f.camera = Rect{{-1.0, -1.0}, {9.0, 7.0}};
  const Image img = renderer().render(build_frame_scene(f, 640, 440));
  expect_golden("frame_heatmap", img, {24, 0.002});
}

PlotSpec panel() {
  PlotSpec p;
  p.title = "Minimum inter-agent distance";
  p.x_label = "t [s]";
  p.y_label = "distance [m]";
  for (int k = 0; k < 3; ++k) {
    Series s;
    s.label = k == 0 ? "flockbox filter" : k == 1 ? "paper filter" : "no filter";
    s.dashed = k == 2;
    for (int i = 0; i <= 200; ++i) {
      const double t = 0.1 * i;
      s.xs.push_back(t);
      s.ys.push_back(0.45 + (1.5 - 0.4 * k) * std::exp(-0.2 * t) * (1 + 0.15 * std::sin(1.3 * t + k)) - 0.12 * k);
    }
    p.series.push_back(s);
  }
  p.hlines.push_back({0.4, "safety distance 2r", {110, 110, 110, 255}, true});
  return p;
}

TEST(Golden, PlotPanel) {
  const Image img = renderer().render(build_plot_scene(panel(), 800, 600));
  expect_golden("plot_panel", img, {24, 0.002});
}

TEST(Golden, SameSceneTwiceGivesIdenticalPng) {
  const Scene s = build_plot_scene(panel(), 400, 300);
  const auto a = encode_png(renderer().render(s), {{"seed", "1"}});
  const auto b = encode_png(renderer().render(s), {{"seed", "1"}});
  EXPECT_EQ(a, b);
  FrameData f = flock(6);
  const auto c = encode_png(renderer().render(build_frame_scene(f, 320, 240)));
  const auto d = encode_png(renderer().render(build_frame_scene(f, 320, 240)));
  EXPECT_EQ(c, d);
}

TEST(Golden, ComparatorDetectsChange) {
  // The comparator itself must be able to fail: a tampered render differs from the golden.
  const fs::path golden = source_dir() / "tests" / "golden" / "plot_panel.png";
  if (!fs::exists(golden) || update_requested()) GTEST_SKIP() << "no golden yet";
  Image img = renderer().render(build_plot_scene(panel(), 800, 600));
  for (int y = 100; y < 200; ++y)
    for (int x = 100; x < 200; ++x) img.set(x, y, {255, 0, 255, 255});
  EXPECT_NONFATAL_FAILURE(expect_golden("plot_panel", img, {24, 0.002}), "differ by");
}

TEST(Golden, CrowdedFrame) {
  // n = 60 on a ring with chords: edges solid, thin and faded; the legend where no data is.
  FrameData f = flock(60);
  for (int i = 0; i < 60; ++i) f.edges.push_back({i, (i + 7) % 60, false});
  f.gradient_arrows.clear();
  f.headings.clear();
  f.radii = {0.04};
  f.source = Vec2(6.5, 5.0);
  f.title = "60 agents";
  const Image img = renderer().render(build_frame_scene(f, 480, 480));
  expect_golden("frame_crowd", img, {24, 0.002});
}

TEST(Golden, PlotManyEdges) {
  // 28 edge series: one legend entry "edges (28)" with a colour scale, translucent thin lines.
  PlotSpec p;
  p.title = "Inter-agent gradient difference";
  p.x_label = "t [s]";
  p.y_label = "mu_ij [signal/m]";
  p.legend_group = "edges";
  for (int k = 0; k < 28; ++k) {
    Series s;
    s.label = "edge (" + std::to_string(k / 7) + "," + std::to_string(k % 7 + 1) + ")";
    for (int i = 0; i <= 150; ++i) {
      const double t = 0.2 * i;
      s.xs.push_back(t);
      s.ys.push_back(0.6 + 0.25 * k * (1 - std::exp(-0.3 * t)) + 2.0 * std::exp(-0.5 * t) * std::cos(0.1 * k * t));
    }
    p.series.push_back(s);
  }
  p.hlines.push_back({0.5, "d_r", {200, 30, 30, 255}, true});
  const Image img = renderer().render(build_plot_scene(p, 640, 480));
  expect_golden("plot_many_edges", img, {24, 0.002});
}
