// Exact-pixel tests of the OSMesa renderer's primitives (no goldens).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "render/renderer.hpp"

using namespace flockbox;
using namespace flockbox::render;

namespace {

constexpr Color kWhite{255, 255, 255, 255};
constexpr Color kBlack{0, 0, 0, 255};

Renderer& shared_renderer() {
  static Renderer r([] {
    RendererDef d = DefaultRendererDef();
    d.width = 128;
    d.height = 96;
    return d;
  }());
  return r;
}

Scene screen_scene(int w, int h) {
  Scene s;
  s.width = w;
  s.height = h;
  s.clear = kWhite;
  s.add_layer("items", Space::Screen);
  return s;
}

int count_not(const Image& img, Color bg) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y) == bg ? 0 : 1;
  return n;
}

}  // namespace

TEST(Renderer, ClearColourExactAndSize) {
  Scene s = screen_scene(37, 23);
  s.clear = {12, 200, 99, 255};
  const Image img = shared_renderer().render(s);
  ASSERT_EQ(img.width, 37);
  ASSERT_EQ(img.height, 23);
  ASSERT_EQ(img.pixels.size(), 37u * 23u * 4u);
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x) ASSERT_EQ(img.at(x, y), (Color{12, 200, 99, 255})) << x << "," << y;
}

TEST(Renderer, InvalidSizesThrow) {
  RendererDef d = DefaultRendererDef();
  d.width = 0;
  EXPECT_THROW(Renderer{d}, std::invalid_argument);
  d.width = 8193;
  EXPECT_THROW(Renderer{d}, std::invalid_argument);
  Scene s = screen_scene(9000, 10);
  EXPECT_THROW(shared_renderer().render(s), std::invalid_argument);
}

TEST(Renderer, MissingFontNamesPath) {
  RendererDef d = DefaultRendererDef();
  d.width = d.height = 8;
  d.font_path = "/nonexistent/NoSuchFont.ttf";
  try {
    Renderer r(d);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/NoSuchFont.ttf"), std::string::npos) << e.what();
  }
}

// Disc of radius r = 20 px centred on a pixel corner: the coverage sum (darkness) is within 0.3 % of
// pi r^2 and the count of pixels at least half covered within 1 %; centre exact, far pixels untouched.
TEST(Renderer, FilledDiscAreaMatchesPiRSquared) {
  Scene s = screen_scene(64, 64);
  const double r = 20.0;
  s.layers[0].items.push_back(Disc{{32.0, 32.0}, r, kBlack});
  const Image img = shared_renderer().render(s);
  double coverage = 0.0;
  int half = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double c = 1.0 - img.at(x, y).r / 255.0;
      coverage += c;
      half += c >= 0.5 ? 1 : 0;
    }
  const double area = std::numbers::pi * r * r;
  EXPECT_NEAR(coverage, area, 0.003 * area);
  EXPECT_NEAR(half, area, 0.01 * area);
  EXPECT_EQ(img.at(32, 32), kBlack);
  EXPECT_EQ(img.at(31, 31), kBlack);
  EXPECT_EQ(img.at(32 + 21, 32), kWhite);
  EXPECT_EQ(img.at(10, 10), kWhite);
}

TEST(Renderer, HorizontalLineEndpointsAndColour) {
  Scene s = screen_scene(64, 32);
  const Color red{200, 10, 30, 255};
  s.layers[0].items.push_back(Segment{{10.0, 20.5}, {50.0, 20.5}, LineStyle{red, 1.0f}});
  const Image img = shared_renderer().render(s);
  for (int x = 10; x < 50; ++x) EXPECT_EQ(img.at(x, 20), red) << x;
  EXPECT_EQ(img.at(9, 20), kWhite);
  EXPECT_EQ(img.at(50, 20), kWhite);
  EXPECT_EQ(count_not(img, kWhite), 40);
}

TEST(Renderer, VerticalLineWidth3) {
  Scene s = screen_scene(32, 64);
  const Color blue{0, 0, 255, 255};
  s.layers[0].items.push_back(Segment{{15.5, 5.0}, {15.5, 45.0}, LineStyle{blue, 3.0f}});
  const Image img = shared_renderer().render(s);
  for (int y = 5; y < 45; ++y)
    for (int x = 14; x <= 16; ++x) EXPECT_EQ(img.at(x, y), blue) << x << "," << y;
  EXPECT_EQ(img.at(13, 20), kWhite);
  EXPECT_EQ(img.at(17, 20), kWhite);
  EXPECT_EQ(img.at(15, 4), kWhite);
  EXPECT_EQ(img.at(15, 45), kWhite);
  EXPECT_EQ(count_not(img, kWhite), 3 * 40);
}

TEST(Renderer, FilledRectangleCoversExactlyItsPixels) {
  Scene s = screen_scene(64, 48);
  const Color green{10, 180, 20, 255};
  s.layers[0].items.push_back(Polygon{{{10, 10}, {30, 10}, {30, 20}, {10, 20}}, green});
  const Image img = shared_renderer().render(s);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool in = x >= 10 && x < 30 && y >= 10 && y < 20;
      ASSERT_EQ(img.at(x, y), in ? green : kWhite) << x << "," << y;
    }
}

TEST(Renderer, WorldViewIsYUp) {
  Scene s = screen_scene(40, 40);
  s.layers[0].space = Space::World;
  s.view.world = {{0.0, 0.0}, {4.0, 4.0}};
  s.view.pixels = {{0.0, 0.0}, {40.0, 40.0}};
  const Color c{50, 60, 70, 255};
  // World square [0,1]x[3,4] is the top-left 10x10 pixels.
  s.layers[0].items.push_back(Polygon{{{0, 3}, {1, 3}, {1, 4}, {0, 4}}, c});
  const Image img = shared_renderer().render(s);
  EXPECT_EQ(img.at(0, 0), c);
  EXPECT_EQ(img.at(9, 9), c);
  EXPECT_EQ(img.at(10, 9), kWhite);
  EXPECT_EQ(img.at(0, 10), kWhite);
  EXPECT_EQ(count_not(img, kWhite), 100);
}

TEST(Renderer, NonConvexPolygonEarClipped) {
  Scene s = screen_scene(40, 40);
  const Color c{0, 0, 0, 255};
  // L shape: 20x20 square minus its top-right 10x10 quadrant → 300 pixels.
  s.layers[0].items.push_back(Polygon{{{10, 10}, {20, 10}, {20, 20}, {30, 20}, {30, 30}, {10, 30}}, c});
  const Image img = shared_renderer().render(s);
  EXPECT_EQ(count_not(img, kWhite), 300);
  EXPECT_EQ(img.at(25, 15), kWhite);
  EXPECT_EQ(img.at(15, 15), c);
}

TEST(Renderer, ScissorClipsLayer) {
  Scene s = screen_scene(40, 40);
  s.layers[0].clip = Rect{{0.0, 0.0}, {20.0, 40.0}};
  s.layers[0].items.push_back(Polygon{{{0, 0}, {40, 0}, {40, 40}, {0, 40}}, kBlack});
  const Image img = shared_renderer().render(s);
  EXPECT_EQ(count_not(img, kWhite), 20 * 40);
  EXPECT_EQ(img.at(19, 39), kBlack);
  EXPECT_EQ(img.at(20, 0), kWhite);
}

TEST(Renderer, TextRendersGlyphPixelsInBox) {
  Scene s = screen_scene(200, 60);
  Text t;
  t.pos = {20.0, 40.0};
  t.text = "Flock 42";
  t.size_px = 20.0f;
  t.color = kBlack;
  s.layers[0].items.push_back(t);
  Renderer& r = shared_renderer();
  const TextMetrics m = r.measure_text(t.text, t.size_px);
  const Image img = r.render(s);
  int inside = 0, outside = 0;
  const int x0 = 19, x1 = 20 + static_cast<int>(std::ceil(m.width)) + 1;
  const int y0 = 40 - static_cast<int>(std::ceil(m.ascender)) - 1, y1 = 40 - static_cast<int>(std::floor(m.descender)) + 1;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y) == kWhite) continue;
      (x >= x0 && x < x1 && y >= y0 && y < y1 ? inside : outside)++;
    }
  EXPECT_GT(inside, 100);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(m.width, 60.0);
  EXPECT_LT(m.width, 120.0);
}

TEST(Geometry, TriangulateCountsAndOrientation) {
  EXPECT_EQ(triangulate({{0, 0}, {1, 0}, {1, 1}, {0, 1}}).size(), 6u);
  EXPECT_EQ(triangulate({{0, 0}, {0, 1}, {1, 1}, {1, 0}}).size(), 6u);  // clockwise
  EXPECT_EQ(triangulate({{0, 0}, {2, 0}, {2, 2}, {1, 1}, {0, 2}}).size(), 9u);
  EXPECT_TRUE(triangulate({{0, 0}, {1, 1}}).empty());
}

TEST(Geometry, ContourOfRadialFieldIsCircle) {
  ScalarImage im;
  im.rect = {{-1.0, -1.0}, {1.0, 1.0}};
  im.nx = im.ny = 40;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i) {
      const double x = -1 + (i + 0.5) / 20.0, y = -1 + (j + 0.5) / 20.0;
      im.values.push_back(static_cast<float>(x * x + y * y));
    }
  const auto segs = contour_segments(im, 0.25);
  ASSERT_GT(segs.size(), 20u);
  for (const auto& [a, b] : segs) {
    EXPECT_NEAR(a.norm(), 0.5, 0.02);
    EXPECT_NEAR(b.norm(), 0.5, 0.02);
  }
}

namespace {
double darkness(const Image& img) {
  double c = 0.0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) c += 1.0 - img.at(x, y).r / 255.0;
  return c;
}
}  // namespace

// Fills are antialiased: a right triangle with a slanted hypotenuse covers its area (to 1.5 %: the
// fringe lies outside the edge, so edges are a little bold) with partial pixels along the slant,
// while its axis-aligned legs on pixel edges stay exact.
TEST(Renderer, PolygonFillIsAntialiased) {
  Scene s = screen_scene(64, 64);
  s.layers[0].items.push_back(Polygon{{{10, 10}, {50, 10}, {10, 37.3}}, kBlack});
  const Image img = shared_renderer().render(s);
  EXPECT_NEAR(darkness(img), 0.5 * 40.0 * 27.3, 0.015 * 546.0);
  int partial = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const int v = img.at(x, y).r;
      partial += v > 0 && v < 255 ? 1 : 0;
    }
  EXPECT_GT(partial, 15);  // the pixels whose centre is within half a pixel outside the slant
  for (int x = 10; x < 40; ++x) {
    EXPECT_EQ(img.at(x, 9), kWhite) << x;   // outside the top leg
    EXPECT_EQ(img.at(x, 10), kBlack) << x;  // inside it
  }
  EXPECT_EQ(img.at(9, 20), kWhite);
  EXPECT_EQ(img.at(10, 20), kBlack);
}

// Hollow circles honour dashing: dash 6 / gap 4 keeps about 60 % of the solid ring's ink, and walking
// around the ring meets both ink and gaps.
TEST(Renderer, DashedCircleHasGaps) {
  auto ring = [](bool dashed) {
    Scene s = screen_scene(64, 64);
    s.layers[0].items.push_back(Circle{{32.0, 32.0}, 20.0, LineStyle{kBlack, 2.0f, dashed, 6.0f, 4.0f}});
    return shared_renderer().render(s);
  };
  const Image solid = ring(false), dashed = ring(true);
  const double ratio = darkness(dashed) / darkness(solid);
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 0.7);
  int ink = 0, gap = 0;
  for (int k = 0; k < 180; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 180.0;
    const Color c = dashed.at(static_cast<int>(32.0 + 20.0 * std::cos(a)), static_cast<int>(32.0 + 20.0 * std::sin(a)));
    (c.r < 128 ? ink : gap)++;
  }
  EXPECT_GT(ink, 40);
  EXPECT_GT(gap, 30);
}
