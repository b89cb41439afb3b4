// Frame layout: the world fills the canvas, the legend and the scale bar cover no data, every marker
// stays visible, crowds fade. Rendered with OSMesa and checked pixel by pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "render/frame.hpp"
#include "render/renderer.hpp"

using namespace flockbox;
using namespace flockbox::render;

namespace {

constexpr Color kWhite{255, 255, 255, 255};

Renderer& renderer() {
  static Renderer r;
  return r;
}

// A flock of n agents on a circle around `c`, with trails from `start`, a ring of edges and headings.
FrameData flock(int n, Vec2 c, Vec2 start, double radius = 1.0) {
  FrameData f;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    const Vec2 p = c + radius * Vec2(std::cos(a), std::sin(a));
    f.positions.push_back(p);
    f.headings.push_back(a);
    f.roles.push_back(i == 0 ? AgentRole::Leader : AgentRole::Follower);
    const Vec2 p0 = start + radius * Vec2(std::cos(a), std::sin(a));
    f.initial_positions.push_back(p0);
    std::vector<Vec2> t;
    for (int k = 0; k <= 30; ++k) t.push_back(p0 + (p - p0) * (k / 30.0));
    f.trails.push_back(t);
    f.edges.push_back({i, (i + 1) % n, i == 1});
  }
  f.radii = {0.1};
  f.time = 30.0;
  f.title = "layout";
  return f;
}

// Renders the frame without its screen overlays (header, legend, scale bar): what is left is data.
Image data_only(const FrameData& f, int w, int h) {
  Scene s = build_frame_scene(f, w, h);
  std::erase_if(s.layers, [](const Layer& l) { return l.space == Space::Screen; });
  return renderer().render(s);
}

long non_white_in(const Image& img, const Rect& r) {
  long n = 0;
  for (int y = std::max(0, static_cast<int>(std::floor(r.min.y()))); y < std::min(img.height, static_cast<int>(std::ceil(r.max.y()))); ++y)
    for (int x = std::max(0, static_cast<int>(std::floor(r.min.x()))); x < std::min(img.width, static_cast<int>(std::ceil(r.max.x()))); ++x)
      n += img.at(x, y) == kWhite ? 0 : 1;
  return n;
}

// The legend and scale bar boxes (with their 1 px outline) hold no data pixel, and they do hold
// their own drawing in the full render.
void expect_overlays_clear(const FrameData& f, int w, int h, const std::string& what) {
  const FrameLayout L = layout_frame(f, w, h);
  ASSERT_TRUE(L.legend) << what;
  ASSERT_TRUE(L.scale_bar) << what;
  const Image data = data_only(f, w, h);
  auto grown = [](Rect r) { return Rect{r.min - Vec2(1, 1), r.max + Vec2(2, 2)}; };
  EXPECT_EQ(non_white_in(data, grown(*L.legend)), 0) << what << ": data under the legend";
  EXPECT_EQ(non_white_in(data, grown(*L.scale_bar)), 0) << what << ": data under the scale bar";
  EXPECT_EQ(non_white_in(data, L.header), 0) << what << ": data under the header";
  const Image full = renderer().render(build_frame_scene(f, w, h));
  EXPECT_GT(non_white_in(full, *L.legend), 200) << what;
  EXPECT_GT(non_white_in(full, *L.scale_bar), 20) << what;
}

// Pixel bounding box of everything that is not white.
Rect ink_box(const Image& img) {
  Rect r{{1e9, 1e9}, {-1e9, -1e9}};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y) != kWhite) {
        r.min = r.min.cwiseMin(Vec2(x, y));
        r.max = r.max.cwiseMax(Vec2(x + 1, y + 1));
      }
  return r;
}

}  // namespace

TEST(Frame, WorldFillsTheCanvas) {
  // The default scenario's shape: a flock that left a far corner for the source.
  FrameData f = flock(8, {0.6, 0.6}, {5.0, 5.0}, 0.6);
  f.source = Vec2(0.0, 0.0);
  const Rect ink = ink_box(data_only(f, 800, 800));
  // The binding dimension spans the canvas up to the margins (the old layout used 550 of 800 px).
  EXPECT_GT(std::max(ink.width(), ink.height()), 0.88 * 800) << ink.width() << " x " << ink.height();
  const FrameLayout L = layout_frame(f, 800, 800);
  EXPECT_FALSE(L.legend_strip);  // the empty corners hold the legend
  EXPECT_FALSE(L.scale_bar_strip);
  EXPECT_NEAR(L.view.scale_x(), L.view.scale_y(), 1e-9);  // aspect ratio kept
}

TEST(Frame, LegendAndScaleBarCoverNoData) {
  // Fig. 8 shape: the flock in the top right, the leader's trail to the bottom left.
  FrameData fig8 = flock(5, {4.0, 4.0}, {1.0, 1.0}, 0.8);
  fig8.source = Vec2(0.0, 0.0);
  expect_overlays_clear(fig8, 560, 440, "fig8");

  // clutter_forest shape: arena walls around everything and trees scattered over the whole field.
  FrameData forest = flock(10, {1.0, 1.0}, {4.5, 4.5}, 0.7);
  forest.source = Vec2(0.0, 0.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 6.0);
  for (int k = 0; k < 25; ++k) forest.obstacle_circles.push_back({{u(rng), u(rng)}, 0.15});
  const double x0 = -2.0, y0 = -2.0, x1 = 7.0, y1 = 7.0, w = 0.3;
  auto box = [&](double a, double b, double c, double d) { forest.obstacle_polygons.push_back({{a, b}, {c, b}, {c, d}, {a, d}}); };
  box(x0 - w, y0 - w, x0, y1 + w);
  box(x1, y0 - w, x1 + w, y1 + w);
  box(x0, y0 - w, x1, y0);
  box(x0, y1, x1, y1 + w);
  expect_overlays_clear(forest, 800, 800, "forest");

  // Data everywhere: no free spot, so the legend goes to a reserved strip.
  FrameData dense = flock(6, {2.0, 2.0}, {2.0, 2.0}, 0.5);
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 12; ++j) dense.obstacle_circles.push_back({{i * 0.4, j * 0.4}, 0.12});
  const FrameLayout L = layout_frame(dense, 640, 480);
  EXPECT_TRUE(L.legend_strip);
  expect_overlays_clear(dense, 640, 480, "dense");
}

TEST(Frame, LeaderOnTheSourceStaysVisible) {
  FrameData f = flock(4, {2.0, 2.0}, {4.0, 4.0}, 0.6);
  f.positions[0] = Vec2(0.0, 0.0);
  f.source = Vec2(0.0, 0.0);
  const FrameStyle st = DefaultFrameStyle();
  const FrameLayout L = layout_frame(f, 600, 600);
  const Vec2 c = L.view.to_pixels({0.0, 0.0});
  const double r = 0.1 * L.view.scale_x();
  const Image img = renderer().render(build_frame_scene(f, 600, 600));
  long red = 0, magenta = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Color p = img.at(x, y);
      const double d = (Vec2(x + 0.5, y + 0.5) - c).norm();
      if (d < r - 1.0 && p == st.leader) ++red;
      if (d < r + 14.0 && std::abs(p.r - st.source.r) < 20 && p.g < 40 && std::abs(p.b - st.source.b) < 20) ++magenta;
    }
  // The leader's disc shows inside the source ring (the heading arrow covers a sliver of it).
  EXPECT_GT(red, 0.6 * std::numbers::pi * (r - 1.0) * (r - 1.0)) << "r = " << r << " px";
  EXPECT_GT(magenta, 40);
}

TEST(Frame, CrowdsFadeAndDropDashes) {
  const FrameStyle st = DefaultFrameStyle();
  for (const int n : {10, 80}) {
    FrameData f = flock(n, {0.0, 0.0}, {3.0, 0.0}, 3.0);
    for (auto& e : f.edges) e.active = false;
    const Scene s = build_frame_scene(f, 400, 400);
    int dashed = 0, solid = 0, max_alpha = 0;
    for (const Layer& l : s.layers)
      if (l.name == "edges")
        for (const Item& it : l.items) {
          const auto& seg = std::get<Segment>(it);
          (seg.line.dashed ? dashed : solid)++;
          max_alpha = std::max<int>(max_alpha, seg.line.color.a);
        }
    if (n < st.crowd_n) {
      EXPECT_EQ(dashed, n);
      EXPECT_EQ(max_alpha, st.edge.a);
    } else {
      EXPECT_EQ(solid, n);
      EXPECT_LT(max_alpha, st.edge.a);
    }
  }
}

TEST(Frame, HeaderShowsTheTimeOfTheStateDrawn) {
  FrameData f = flock(3, {0.0, 0.0}, {1.0, 0.0});
  f.time = 30.0;
  f.panel = "(a)";
  const Scene s = build_frame_scene(f, 400, 300);
  std::vector<std::string> texts;
  for (const Layer& l : s.layers)
    if (l.name == "header")
      for (const Item& it : l.items) texts.push_back(std::get<Text>(it).text);
  EXPECT_NE(std::find(texts.begin(), texts.end(), "t = 30.00 s"), texts.end());
  EXPECT_NE(std::find(texts.begin(), texts.end(), "(a)"), texts.end());
}

TEST(Frame, BadInputThrows) {
  FrameData f = flock(3, {0.0, 0.0}, {1.0, 0.0});
  f.headings.pop_back();
  EXPECT_THROW(layout_frame(f, 100, 100), std::invalid_argument);
  f = flock(3, {0.0, 0.0}, {1.0, 0.0});
  f.edges.push_back({0, 7, false});
  EXPECT_THROW(build_frame_scene(f, 100, 100), std::invalid_argument);
}

TEST(Frame, OverlayHintsKeepAVideoStill) {
  FrameData f = flock(5, {4.0, 4.0}, {1.0, 1.0}, 0.8);
  const FrameLayout first = layout_frame(f, 560, 440);
  ASSERT_TRUE(first.legend);
  // A free spot that is not the first choice is kept when hinted ...
  FrameData g = f;
  g.legend_hint = first.legend->min + Vec2(0.0, 8.0);
  const FrameLayout hinted = layout_frame(g, 560, 440);
  ASSERT_TRUE(hinted.legend);
  EXPECT_EQ(hinted.legend->min, *g.legend_hint);
  // ... and abandoned once data lie under it.
  g.positions[1] = first.view.to_world(first.legend->min + Vec2(20.0, 20.0));
  const FrameLayout moved = layout_frame(g, 560, 440);
  ASSERT_TRUE(moved.legend);
  EXPECT_NE(moved.legend->min, *g.legend_hint);
}
