#include "flockbox_source_dir.hpp"
#include "scenario/occupancy_map.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

// '#' = obstacle; the first string is the top image row.
OccupancyGrid grid_from(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  for (const auto& r : rows)
    for (char c : r) g.occupied.push_back(c == '#');
  return g;
}

double polygon_area(const std::vector<Vec2>& v) {
  double s = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    s += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * s;
}

// Every piece: Box2D-valid (world validator), strictly convex CCW, ≤ 8 vertices; areas add up.
void check_pieces(const OccupancyPolygons& r) {
  double sum = 0.0;
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    const ObstacleDef& o = r.obstacles[i];
    ASSERT_EQ(o.kind, ObstacleDef::Kind::kPolygon);
    ASSERT_GE(o.vertices.size(), 3u);
    ASSERT_LE(o.vertices.size(), static_cast<std::size_t>(kMaxPolygonVertices));
    EXPECT_NO_THROW(validate(o, static_cast<int>(i)));
    sum += polygon_area(o.vertices);
  }
  double outlines = 0.0;
  for (const auto& l : r.outlines) {
    EXPECT_GT(polygon_area(l), 0.0);
    outlines += polygon_area(l);
  }
  EXPECT_NEAR(outlines, r.outline_area, 1e-9 * r.outline_area);
  EXPECT_NEAR(sum, r.piece_area, 1e-9 * r.outline_area);
  EXPECT_NEAR(r.piece_area + r.cleanup_area, r.outline_area, 1e-9 * r.outline_area);
}

OccupancyMapDef exact_def(double scale = 0.1) {
  OccupancyMapDef d = DefaultOccupancyMapDef();
  d.metres_per_pixel = scale;
  d.simplify_tolerance = 0.0;
  return d;
}

TEST(OccupancyMap, LShapeIsTwoConvexPiecesWithExactArea) {
  const auto g = grid_from({
      "........",
      ".##.....",
      ".##.....",
      ".##.....",
      ".######.",
      ".######.",
      "........",
  });
  OccupancyMapDef d = exact_def(0.5);
  d.origin = {10.0, -2.0};
  const auto r = polygons_from_grid(g, d);
  check_pieces(r);
  EXPECT_EQ(r.dark_pixels, 18);
  EXPECT_EQ(r.outlines.size(), 1u);
  EXPECT_EQ(r.outlines[0].size(), 6u);  // an L has 6 corners
  EXPECT_EQ(r.obstacles.size(), 2u);    // optimal partition of an L
  EXPECT_DOUBLE_EQ(r.dark_area, 18 * 0.25);
  EXPECT_DOUBLE_EQ(r.piece_area, 18 * 0.25);
  EXPECT_DOUBLE_EQ(r.cleanup_area, 0.0);
  // Bottom-left of the L is pixel (col 1, row 5) → world (10 + 0.5, −2 + 0.5).
  double xmin = 1e9, ymin = 1e9;
  for (const auto& v : r.outlines[0]) xmin = std::min(xmin, v.x()), ymin = std::min(ymin, v.y());
  EXPECT_DOUBLE_EQ(xmin, 10.5);
  EXPECT_DOUBLE_EQ(ymin, -1.5);
}

TEST(OccupancyMap, RingWithIslandIsCutIntoHoleFreePieces) {
  const auto g = grid_from({
      "............",
      ".##########.",
      ".##########.",
      ".##......##.",
      ".##......##.",
      ".##..##..##.",
      ".##..##..##.",
      ".##......##.",
      ".##########.",
      "............",
  });
  const auto r = polygons_from_grid(g, exact_def());
  check_pieces(r);
  EXPECT_EQ(r.dark_pixels, 20 + 2 * 2 * 5 + 10 + 4);
  EXPECT_NEAR(r.piece_area, r.dark_area, 1e-12);
  EXPECT_GE(r.outlines.size(), 3u);  // ring cut into two bands + the island
  // The hole stays free: its centre (between ring and island) is in no piece.
  auto inside = [&](const Vec2& p) {
    for (const auto& o : r.obstacles) {
      bool in = true;
      for (std::size_t i = 0; i < o.vertices.size(); ++i) {
        const Vec2 a = o.vertices[i], b = o.vertices[(i + 1) % o.vertices.size()];
        if ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() <= 0) in = false;
      }
      if (in) return true;
    }
    return false;
  };
  EXPECT_FALSE(inside({0.35, 0.35}));  // hole pixel (col 3, row 6)
  EXPECT_TRUE(inside({0.55, 0.35}));   // island pixel (col 5, row 6)
  EXPECT_TRUE(inside({0.15, 0.55}));   // ring
}

TEST(OccupancyMap, DiagonalNeighboursAreSeparateAndSelfSaddleIsChamfered) {
  auto r = polygons_from_grid(grid_from({"....", ".#..", "..#.", "...."}), exact_def(0.1));
  check_pieces(r);
  EXPECT_EQ(r.outlines.size(), 2u);  // two regions touching at a corner
  EXPECT_NEAR(r.outline_area, 2.0 * 0.01, 1e-12);
  // One region whose outline touches itself at a corner: chamfered to stay simple.
  r = polygons_from_grid(grid_from({"......", "..###.", "..#.#.", "...##.", "......"}), exact_def(0.1));
  check_pieces(r);
  EXPECT_EQ(r.outlines.size(), 1u);
  EXPECT_NEAR(r.outline_area, (7.0 - 1.0 / 16.0) * 0.01, 1e-12);
}

TEST(OccupancyMap, RandomNoiseStressKeepsValidityAndArea) {
  for (const auto& [seed, fill] : std::vector<std::pair<int, double>>{{5, 0.45}, {6, 0.3}, {7, 0.6}, {8, 0.52}})
  for (double tol : {0.0, 0.05, 0.2}) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " tol " + std::to_string(tol));
    Rng rng(static_cast<std::uint64_t>(seed));
    OccupancyGrid g;
    g.width = 48;
    g.height = 40;
    for (int i = 0; i < g.width * g.height; ++i) g.occupied.push_back(rng.uniform() < fill);
    OccupancyMapDef d = exact_def(0.05);
    d.simplify_tolerance = tol;
    const auto r = polygons_from_grid(g, d);
    check_pieces(r);
    EXPECT_GT(r.obstacles.size(), 50u);
    EXPECT_LT(r.cleanup_area, 1e-3 * r.dark_area);
    if (tol == 0.0) {  // exact outlines: only the saddle chamfers differ from the pixel area
      EXPECT_LT(r.dark_area - r.outline_area, 0.05 * r.dark_area);
      EXPECT_GE(r.dark_area, r.outline_area);
    }
  }
}

TEST(OccupancyMap, DiscsAreaWithinSimplificationTolerance) {
  OccupancyGrid g;
  g.width = g.height = 96;
  g.occupied.assign(96 * 96, 0);
  const double cx[3] = {20, 60, 70}, cy[3] = {25, 30, 72}, rad[3] = {12, 8, 17};
  double perimeter_px = 0.0;
  for (int k = 0; k < 3; ++k) {
    perimeter_px += 2.0 * std::numbers::pi * rad[k] * 4.0 / std::numbers::pi;  // staircase length
    for (int row = 0; row < 96; ++row)
      for (int col = 0; col < 96; ++col)
        if (std::hypot(col + 0.5 - cx[k], row + 0.5 - cy[k]) < rad[k]) g.occupied[row * 96 + col] = 1;
  }
  OccupancyMapDef d = exact_def(0.05);
  d.simplify_tolerance = 0.05;  // one pixel
  const auto r = polygons_from_grid(g, d);
  check_pieces(r);
  EXPECT_EQ(r.outlines.size(), 3u);
  EXPECT_DOUBLE_EQ(r.cleanup_area, 0.0);
  EXPECT_NEAR(r.outline_area, r.dark_area, perimeter_px * 0.05 * d.simplify_tolerance);
  std::size_t verts = 0;
  for (const auto& l : r.outlines) verts += l.size();
  EXPECT_LT(verts, 200u);  // simplified from thousands of pixel corners
}

std::string write_png(const std::vector<std::uint8_t>& ga, int w, int h) {
  static int counter = 0;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("flockbox_occ_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".png"))
                               .string();
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(w);
  img.height = static_cast<png_uint_32>(h);
  img.format = PNG_FORMAT_GA;
  EXPECT_TRUE(png_image_write_to_file(&img, path.c_str(), 0, ga.data(), 0, nullptr)) << img.message;
  return path;
}

TEST(OccupancyMap, PngThresholdInvertAndAlpha) {
  // 3 x 2: gray 0, 100, 200 / 50 (transparent), 255, 127.
  const std::vector<std::uint8_t> ga{0, 255, 100, 255, 200, 255, 50, 0, 255, 255, 127, 255};
  const std::string path = write_png(ga, 3, 2);
  auto g = load_occupancy_png(path, 128, false);
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(g.occupied, (std::vector<std::uint8_t>{1, 1, 0, 0, 0, 1}));
  g = load_occupancy_png(path, 90, false);
  EXPECT_EQ(g.occupied, (std::vector<std::uint8_t>{1, 0, 0, 0, 0, 0}));
  g = load_occupancy_png(path, 128, true);
  EXPECT_EQ(g.occupied, (std::vector<std::uint8_t>{0, 0, 1, 0, 1, 0}));
  OccupancyMapDef d = exact_def(1.0);
  d.path = path;
  const auto r = load_occupancy_map(d);
  EXPECT_EQ(r.dark_pixels, 3);
  std::filesystem::remove(path);
}

TEST(OccupancyMap, ShippedExampleMapsLoad) {
  const std::filesystem::path dir = std::filesystem::path(FLOCKBOX_SOURCE_DIR) / "assets" / "maps";
  for (const char* name : {"rooms_128.png", "blobs_64.png"}) {
    OccupancyMapDef d = DefaultOccupancyMapDef();
    d.path = (dir / name).string();
    const auto r = load_occupancy_map(d);
    check_pieces(r);
    EXPECT_GT(r.obstacles.size(), 5u) << name;
    EXPECT_NEAR(r.piece_area, r.dark_area, 0.05 * r.dark_area) << name;
  }
}

TEST(OccupancyMap, ValidationAndJson) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { load_occupancy_png("/nonexistent/map.png"); }).find("map.path"), std::string::npos);
  OccupancyMapDef d = DefaultOccupancyMapDef();
  d.metres_per_pixel = 0.0;
  EXPECT_NE(message([&] { validate(d); }).find("map.metres_per_pixel"), std::string::npos);
  EXPECT_NE(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"scale", 1}}); }).find("map.scale"),
            std::string::npos);
  EXPECT_NE(message([] { occupancy_map_def_from_json({{"metres_per_pixel", 0.1}}); }).find("map.path"), std::string::npos);
  EXPECT_NE(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"threshold", 0}}); }).find("map.threshold"),
            std::string::npos);
  const auto j = occupancy_map_def_from_json(
      {{"path", "m.png"}, {"metres_per_pixel", 0.2}, {"origin", {1, 2}}, {"invert", true}}, "/base");
  EXPECT_EQ(j.path, "/base/m.png");
  EXPECT_EQ(j.metres_per_pixel, 0.2);
  EXPECT_EQ(j.origin, Vec2(1, 2));
  EXPECT_TRUE(j.invert);
  // The one reader's formats: unknown keys list what the spec may hold; a null or a whole float is refused
  // like any value of the wrong type (as the map reader always did).
  EXPECT_EQ(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"scale", 1}}); }),
            "map: unknown key 'map.scale' (allowed here: invert, metres_per_pixel, origin, path, simplify_tolerance, threshold)");
  EXPECT_EQ(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"threshold", nullptr}}); }),
            "map: key 'map.threshold' = null: must be an integer");
  EXPECT_EQ(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"threshold", 100.0}}); }),
            "map: key 'map.threshold' = 100.0: must be an integer");
  EXPECT_EQ(message([] { occupancy_map_def_from_json({{"path", "a.png"}, {"origin", {1}}}); }),
            "map: key 'map.origin' = [1]: must be [x, y] in metres");
  OccupancyGrid bad;
  bad.width = 2;
  bad.height = 2;
  bad.occupied = {1, 0, 1};
  EXPECT_THROW(polygons_from_grid(bad, DefaultOccupancyMapDef()), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
