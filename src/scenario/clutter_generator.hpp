#pragma once
// Seeded obstacle clutter: uniform discs/boxes at a target area density, Poisson-disk "forests"
// and walls with gaps (corridors). Every generator respects keep-out discs (agent starts, source)
// and never hangs: it stops after a bounded number of attempts and reports what it achieved.
// JSON keys: docs/clutter.md.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/math_types.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

/// A disc no obstacle may overlap (touching is allowed). `radius` already includes any margin.
struct KeepOut {
  Vec2 center{0.0, 0.0};  ///< m
  double radius = 0.0;    ///< m, ≥ 0
};

/// Axis-aligned rectangle [min, max] that obstacles must lie inside.
struct ClutterRegion {
  Vec2 min{-10.0, -10.0};  ///< m
  Vec2 max{10.0, 10.0};    ///< m, > min on both axes
};

struct ClutterResult {
  std::vector<ObstacleDef> obstacles;
  double requested_density = 0.0;  ///< fraction of the region area (0 when the generator has no target)
  double achieved_density = 0.0;   ///< obstacle area / region area (obstacles never overlap each other)
  bool met = true;                 ///< false when the target was not reached or walls were cut by keep-outs
  long attempts = 0;               ///< candidate placements tried
  std::string message;             ///< one line, e.g. "achieved density 0.18 of requested 0.30 after 20000 attempts"
};

/// Random discs and rotated boxes, non-overlapping, fully inside the region.
struct UniformClutterDef {
  ClutterRegion region;
  double density = 0.1;           ///< target covered fraction, [0, 0.9); random packing jams near 0.5
  double box_fraction = 0.5;      ///< probability a candidate is a box, [0, 1]
  double radius_min = 0.2;        ///< m, disc radius range, 0 < min ≤ max (typ 0.1–1)
  double radius_max = 0.5;        ///< m
  double half_extent_min = 0.15;  ///< m, box half side range (each side drawn separately), 0 < min ≤ max
  double half_extent_max = 0.5;   ///< m
  double min_gap = 0.0;           ///< m, minimum surface gap between obstacles, ≥ 0
  long max_attempts = 20000;      ///< ≥ 1
};
UniformClutterDef DefaultUniformClutterDef();

/// Poisson-disk forest: discs with a minimum surface gap (dart throwing on a grid).
struct ForestClutterDef {
  ClutterRegion region;
  double density = 0.1;      ///< target covered fraction, [0, 0.9); ignored when saturate
  bool saturate = false;     ///< fill until max_attempts consecutive darts fail (maximal packing)
  double radius_min = 0.2;   ///< m, trunk radius range, 0 < min ≤ max (typ 0.1–0.5)
  double radius_max = 0.3;   ///< m
  double min_gap = 0.6;      ///< m, minimum surface gap between trunks, ≥ 0 (typ a few agent diameters)
  long max_attempts = 20000; ///< ≥ 1; with saturate: consecutive failures before stopping
};
ForestClutterDef DefaultForestClutterDef();

/// A gap in a wall: centre at fraction `at` of the wall length from `from`, width in metres.
struct WallGap {
  double at = 0.5;     ///< [0, 1]
  double width = 1.0;  ///< m, > 0
};

/// A straight wall of thickness `thickness` from `from` to `to` (centre line), built from boxes.
struct ClutterWall {
  Vec2 from{0.0, -10.0};            ///< m
  Vec2 to{0.0, 10.0};               ///< m, ≠ from
  std::vector<WallGap> gaps;        ///< fixed gaps
  int random_gaps = 0;              ///< extra gaps at random non-overlapping positions, ≥ 0
  double random_gap_width_min = 1.0;  ///< m, > 0
  double random_gap_width_max = 1.0;  ///< m, ≥ min
};

/// Walls with gaps. Keep-outs cut extra openings into walls (reported, met = false).
struct CorridorClutterDef {
  ClutterRegion region;        ///< for the density figure only (walls may leave it)
  double thickness = 0.3;      ///< m, > 0
  std::vector<ClutterWall> walls;
  long max_attempts = 1000;    ///< per random gap, ≥ 1
};
/// One wall across the middle of the default region (x = 0) with a 2 m gap at its centre.
CorridorClutterDef DefaultCorridorClutterDef();
/// Two parallel walls from `from` to `to`, `width` apart (centre lines), forming a corridor.
std::vector<ClutterWall> CorridorWalls(const Vec2& from, const Vec2& to, double width);

/// Throw std::invalid_argument naming the key, the value and the rule.
void validate(const UniformClutterDef& def);
void validate(const ForestClutterDef& def);
void validate(const CorridorClutterDef& def);
void validate_keep_out(std::span<const KeepOut> keep_out);

ClutterResult generate_uniform_clutter(const UniformClutterDef& def, std::span<const KeepOut> keep_out,
                                       std::uint64_t seed);
ClutterResult generate_forest(const ForestClutterDef& def, std::span<const KeepOut> keep_out,
                              std::uint64_t seed);
ClutterResult generate_corridor(const CorridorClutterDef& def, std::span<const KeepOut> keep_out,
                                std::uint64_t seed);

/// {"type": "uniform"|"forest"|"corridor", ...}; unknown keys are rejected (std::invalid_argument
/// naming "clutter.<key>"). Keys and defaults: docs/clutter.md.
ClutterResult generate_clutter(const nlohmann::json& spec, std::span<const KeepOut> keep_out, std::uint64_t seed);

/// Parsers used by generate_clutter (the "type" key must match or be absent).
UniformClutterDef uniform_clutter_from_json(const nlohmann::json& spec);
ForestClutterDef forest_clutter_from_json(const nlohmann::json& spec);
CorridorClutterDef corridor_clutter_from_json(const nlohmann::json& spec);

/// Signed surface distance between two circle/box/polygon obstacles (< 0: overlapping, 0: touching).
/// Exact for circles and convex polygons. For tests and callers that add their own obstacles.
double obstacle_clearance(const ObstacleDef& a, const ObstacleDef& b);
/// Surface distance from an obstacle to a keep-out disc (< 0: overlapping).
double obstacle_clearance(const ObstacleDef& a, const KeepOut& k);
/// Area of a circle/box/polygon obstacle (m²).
double obstacle_area(const ObstacleDef& a);

}  // namespace flockbox
