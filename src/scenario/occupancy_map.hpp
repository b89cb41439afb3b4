#pragma once
// Occupancy images → Box2D-ready convex obstacles. Dark pixels are obstacles. Outlines are traced
// on the pixel edges (exact rectilinear boundaries), simplified with Douglas–Peucker, and split into
// convex pieces with CGAL's polygon partition, then into pieces of ≤ kMaxPolygonVertices.
//
// Topology: dark regions are 4-connected (diagonal-only neighbours are separate regions); at such
// a saddle corner both outlines are chamfered by 1/4 pixel (area loss 1/16 px² per saddle) so every
// outline is a simple polygon. A region with holes is cut along horizontal pixel lines (one per hole,
// at the row above the hole's lowest row) into hole-free bands before partitioning; the pieces tile
// the region exactly (up to the simplification). Pieces of neighbouring outlines may overlap by at
// most the simplification tolerance.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/math_types.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

struct OccupancyMapDef {
  std::string path;                 ///< PNG file (gray, RGB, with or without alpha; 8 or 16 bit)
  double metres_per_pixel = 0.05;   ///< m/px, > 0 (typ 0.01–0.1)
  Vec2 origin{0.0, 0.0};            ///< m, world position of the image's lower-left corner
  int threshold = 128;              ///< gray in [0, 255]; gray < threshold is an obstacle, in [1, 255]
  bool invert = false;              ///< gray ≥ threshold is an obstacle instead
  double simplify_tolerance = 0.05; ///< m, Douglas–Peucker tolerance, ≥ 0 (0 = exact pixel outlines)
};
OccupancyMapDef DefaultOccupancyMapDef();
void validate(const OccupancyMapDef& def);

/// Binary occupancy on the pixel grid; row 0 is the TOP image row (as stored in the PNG).
struct OccupancyGrid {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> occupied;  ///< (height x width) row-major, 1 = obstacle
  bool at(int col, int row) const { return occupied[static_cast<std::size_t>(row) * width + col] != 0; }
};

/// Reads a PNG with libpng; pixels with alpha < 128 are free. Throws std::invalid_argument naming the
/// path when the file cannot be read.
OccupancyGrid load_occupancy_png(const std::string& path, int threshold = 128, bool invert = false);

struct OccupancyPolygons {
  std::vector<ObstacleDef> obstacles;        ///< kPolygon, strictly convex, CCW, 3..8 vertices, world coords
  std::vector<std::vector<Vec2>> outlines;   ///< simplified hole-free outlines that were partitioned (CCW, m)
  long dark_pixels = 0;
  double dark_area = 0.0;     ///< dark_pixels · scale² (m²)
  double outline_area = 0.0;  ///< Σ outline areas (m²)
  double piece_area = 0.0;    ///< Σ convex piece areas (m²) = outline_area − cleanup_area
  double cleanup_area = 0.0;  ///< m² dropped so Box2D accepts every piece (edges < 1 cm, flat corners, tiny
                              ///< pieces); 0 unless pixels are ≲ 2 cm or features are sub-centimetre
};

/// Outlines and convex pieces of a grid; `def.path` and `def.threshold` are not used.
OccupancyPolygons polygons_from_grid(const OccupancyGrid& grid, const OccupancyMapDef& def);
/// load_occupancy_png + polygons_from_grid.
OccupancyPolygons load_occupancy_map(const OccupancyMapDef& def);

/// {"path", "metres_per_pixel", "origin": [x, y], "threshold", "invert", "simplify_tolerance"}; unknown
/// keys are rejected (std::invalid_argument naming "map.<key>"). A relative path is resolved against
/// `base_dir` (the scenario file's folder).
OccupancyMapDef occupancy_map_def_from_json(const nlohmann::json& spec, const std::filesystem::path& base_dir = {});

}  // namespace flockbox
