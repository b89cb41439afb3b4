#include "scenario/clutter_generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/random.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/json_reader.hpp"

namespace flockbox {
namespace {

using Kind = ObstacleDef::Kind;
constexpr double kPi = std::numbers::pi;

[[noreturn]] void bad(const std::string& key, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("clutter: key '" + key + "' = " + value + ": " + rule);
}
void require(bool ok, const std::string& key, double value, const std::string& rule) {
  if (!ok || std::isnan(value)) bad(key, short_number(value), rule);
}

// ---- geometry -------------------------------------------------------------------------------

ObstacleDef make_circle(const Vec2& c, double r) {
  ObstacleDef o;
  o.kind = Kind::kCircle;
  o.center = c;
  o.radius = r;
  return o;
}
ObstacleDef make_box(const Vec2& c, const Vec2& h, double angle) {
  ObstacleDef o;
  o.kind = Kind::kBox;
  o.center = c;
  o.half_extents = h;
  o.angle = angle;
  return o;
}

std::vector<Vec2> corners(const ObstacleDef& o) {
  if (o.kind == Kind::kPolygon) return o.vertices;
  const Vec2 u = heading(o.angle), v = perp_ccw(u);
  const double hx = o.half_extents.x(), hy = o.half_extents.y();
  return {o.center - hx * u - hy * v, o.center + hx * u - hy * v, o.center + hx * u + hy * v,
          o.center - hx * u + hy * v};
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Distance from p to the boundary of a CCW convex polygon, negative when p is inside.
double signed_point_polygon(const Vec2& p, const std::vector<Vec2>& poly) {
  bool inside = true;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % poly.size()];
    if (cross(b - a, p - a) < 0.0) inside = false;
    d = std::min(d, point_segment_distance(p, a, b));
  }
  return inside ? -d : d;
}

// Largest separation of the two convex polygons' projections over their edge normals (SAT).
double sat_separation(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 e = p[(i + 1) % p.size()] - p[i];
      const double len = e.norm();
      if (len <= 0.0) continue;
      const Vec2 n(e.y() / len, -e.x() / len);  // outward for CCW
      double pmax = -std::numeric_limits<double>::infinity();
      double qmin = std::numeric_limits<double>::infinity();
      for (const Vec2& v : p) pmax = std::max(pmax, n.dot(v));
      for (const Vec2& v : q) qmin = std::min(qmin, n.dot(v));
      best = std::max(best, qmin - pmax);
    }
  }
  return best;
}

double polygon_polygon(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  const double s = sat_separation(a, b);
  if (s <= 0.0) return s;
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    for (const Vec2& v : p)
      for (std::size_t i = 0; i < q.size(); ++i) d = std::min(d, point_segment_distance(v, q[i], q[(i + 1) % q.size()]));
  }
  return d;
}

double bounding_radius(const ObstacleDef& o) {
  if (o.kind == Kind::kCircle) return o.radius;
  if (o.kind == Kind::kBox) return o.half_extents.norm();
  double r = 0.0;
  for (const Vec2& v : o.vertices) r = std::max(r, (v - o.center).norm());
  return r;
}

Vec2 reference_point(const ObstacleDef& o) {
  if (o.kind != Kind::kPolygon) return o.center;
  Vec2 c = Vec2::Zero();
  for (const Vec2& v : o.vertices) c += v;
  return o.vertices.empty() ? c : Vec2(c / static_cast<double>(o.vertices.size()));
}

// ---- spatial hash for placed obstacles ------------------------------------------------------

class Placed {
 public:
  Placed(const ClutterRegion& region, double cell) : origin_(region.min), cell_(cell) {}

  // True when `o` keeps at least `gap` from every placed obstacle.
  bool clear(const ObstacleDef& o, double gap) const {
    const Vec2 c = reference_point(o);
    const double reach = bounding_radius(o) + max_bound_ + gap;
    const int k = static_cast<int>(std::ceil(reach / cell_));
    const auto [cx, cy] = key(c);
    for (int dx = -k; dx <= k; ++dx)
      for (int dy = -k; dy <= k; ++dy) {
        auto it = cells_.find({cx + dx, cy + dy});
        if (it == cells_.end()) continue;
        for (std::size_t idx : it->second) {
          const ObstacleDef& p = items_[idx];
          if ((reference_point(p) - c).norm() >= bounding_radius(p) + bounding_radius(o) + gap) continue;
          if (obstacle_clearance(o, p) < gap) return false;
        }
      }
    return true;
  }
  void add(const ObstacleDef& o) {
    cells_[key(reference_point(o))].push_back(items_.size());
    max_bound_ = std::max(max_bound_, bounding_radius(o));
    items_.push_back(o);
  }
  std::vector<ObstacleDef>& items() { return items_; }

 private:
  std::pair<int, int> key(const Vec2& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / cell_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / cell_))};
  }
  Vec2 origin_;
  double cell_;
  double max_bound_ = 0.0;
  std::map<std::pair<int, int>, std::vector<std::size_t>> cells_;
  std::vector<ObstacleDef> items_;
};

bool clear_of_keep_out(const ObstacleDef& o, std::span<const KeepOut> keep_out) {
  for (const KeepOut& k : keep_out)
    if (obstacle_clearance(o, k) < 0.0) return false;
  return true;
}

void validate_region(const ClutterRegion& r) {
  for (int i = 0; i < 2; ++i) {
    const std::string axis = i == 0 ? "x" : "y";
    require(std::isfinite(r.min[i]) && std::isfinite(r.max[i]), "region.min/max." + axis, r.min[i],
            "must be finite");
    // Checked before any cell index is computed: a bound of 9.2e18 would overflow the spatial hash's int.
    require(std::abs(r.min[i]) <= kWorldExtent, "region.min." + axis, r.min[i],
            "must lie in the world extent |x|, |y| <= " + short_number(kWorldExtent) + " m");
    require(std::abs(r.max[i]) <= kWorldExtent, "region.max." + axis, r.max[i],
            "must lie in the world extent |x|, |y| <= " + short_number(kWorldExtent) + " m");
    require(r.max[i] > r.min[i], "region.max." + axis, r.max[i], "must be > region.min." + axis + " = " + short_number(r.min[i]));
  }
}
double region_area(const ClutterRegion& r) { return (r.max - r.min).prod(); }

// A generator stops with an error instead of filling memory: 2000 m x 2000 m of 1 mm discs is 1e12.
void check_count(std::size_t placed) {
  if (static_cast<long>(placed) > kMaxObstacles)
    bad("density", std::to_string(placed) + " obstacles",
        "more than " + std::to_string(kMaxObstacles) + " obstacles (stated input limit): shrink the region or grow the sizes");
}

std::string density_message(const char* what, double achieved, double requested, long attempts, std::size_t n) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: achieved density %.3f of requested %.3f after %ld attempts (%zu obstacles)", what,
                achieved, requested, attempts, n);
  return buf;
}

}  // namespace

// ---- public geometry -----------------------------------------------------------------------

double obstacle_area(const ObstacleDef& a) {
  switch (a.kind) {
    case Kind::kCircle: return kPi * a.radius * a.radius;
    case Kind::kBox: return 4.0 * a.half_extents.x() * a.half_extents.y();
    case Kind::kPolygon: {
      double s = 0.0;
      for (std::size_t i = 0; i < a.vertices.size(); ++i) s += cross(a.vertices[i], a.vertices[(i + 1) % a.vertices.size()]);
      return 0.5 * s;
    }
  }
  return 0.0;
}

double obstacle_clearance(const ObstacleDef& a, const ObstacleDef& b) {
  if (a.kind == Kind::kCircle && b.kind == Kind::kCircle) return (a.center - b.center).norm() - a.radius - b.radius;
  if (a.kind == Kind::kCircle) return signed_point_polygon(a.center, corners(b)) - a.radius;
  if (b.kind == Kind::kCircle) return signed_point_polygon(b.center, corners(a)) - b.radius;
  return polygon_polygon(corners(a), corners(b));
}

double obstacle_clearance(const ObstacleDef& a, const KeepOut& k) {
  return obstacle_clearance(a, make_circle(k.center, k.radius));
}

// ---- defaults and validation ---------------------------------------------------------------

UniformClutterDef DefaultUniformClutterDef() { return {}; }
ForestClutterDef DefaultForestClutterDef() { return {}; }
CorridorClutterDef DefaultCorridorClutterDef() {
  CorridorClutterDef d;
  ClutterWall w;
  w.from = {0.0, d.region.min.y()};
  w.to = {0.0, d.region.max.y()};
  w.gaps = {WallGap{0.5, 2.0}};
  d.walls = {w};
  return d;
}

std::vector<ClutterWall> CorridorWalls(const Vec2& from, const Vec2& to, double width) {
  if (!(width > 0.0)) bad("width", short_number(width), "corridor width must be > 0");
  const Vec2 d = to - from;
  if (!(d.norm() > 0.0)) bad("to", "[" + short_number(to.x()) + ", " + short_number(to.y()) + "]", "must differ from 'from'");
  const Vec2 n = perp_ccw(d.normalized()) * (0.5 * width);
  ClutterWall a, b;
  a.from = from + n;
  a.to = to + n;
  b.from = from - n;
  b.to = to - n;
  return {a, b};
}

void validate_keep_out(std::span<const KeepOut> keep_out) {
  for (std::size_t i = 0; i < keep_out.size(); ++i) {
    const std::string key = "keep_out[" + std::to_string(i) + "]";
    require(keep_out[i].center.allFinite(), key + ".center", keep_out[i].center.x(), "must be finite");
    require(std::isfinite(keep_out[i].radius) && keep_out[i].radius >= 0.0, key + ".radius", keep_out[i].radius,
            "must be finite and >= 0");
  }
}

void validate_sizes(double lo, double hi, const std::string& lo_key, const std::string& hi_key) {
  require(lo >= kMinLength, lo_key, lo, "must be >= " + short_number(kMinLength) + " m");
  require(hi >= lo && hi <= kWorldExtent, hi_key, hi,
          "must be in [" + lo_key + " = " + short_number(lo) + ", " + short_number(kWorldExtent) + "] m");
}
void validate_attempts(long attempts) {
  require(attempts >= 1 && attempts <= kMaxAttempts, "max_attempts", static_cast<double>(attempts),
          "must be in [1, " + std::to_string(kMaxAttempts) + "]");
}

void validate(const UniformClutterDef& d) {
  validate_region(d.region);
  require(d.density >= 0.0 && d.density < 0.9, "density", d.density, "must be in [0, 0.9)");
  require(d.box_fraction >= 0.0 && d.box_fraction <= 1.0, "box_fraction", d.box_fraction, "must be in [0, 1]");
  validate_sizes(d.radius_min, d.radius_max, "radius_min", "radius_max");
  validate_sizes(d.half_extent_min, d.half_extent_max, "half_extent_min", "half_extent_max");
  require(d.min_gap >= 0.0 && d.min_gap <= kWorldExtent, "min_gap", d.min_gap, "must be in [0, " + short_number(kWorldExtent) + "] m");
  validate_attempts(d.max_attempts);
}

void validate(const ForestClutterDef& d) {
  validate_region(d.region);
  require(d.density >= 0.0 && d.density < 0.9, "density", d.density, "must be in [0, 0.9)");
  validate_sizes(d.radius_min, d.radius_max, "radius_min", "radius_max");
  require(d.min_gap >= 0.0 && d.min_gap <= kWorldExtent, "min_gap", d.min_gap, "must be in [0, " + short_number(kWorldExtent) + "] m");
  validate_attempts(d.max_attempts);
}

void validate(const CorridorClutterDef& d) {
  validate_region(d.region);
  require(d.thickness >= kMinLength && d.thickness <= kWorldExtent, "thickness", d.thickness,
          "must be in [" + short_number(kMinLength) + ", " + short_number(kWorldExtent) + "] m");
  validate_attempts(d.max_attempts);
  require(d.walls.size() <= 1000, "walls", static_cast<double>(d.walls.size()), "at most 1000 walls");
  for (std::size_t i = 0; i < d.walls.size(); ++i) {
    const ClutterWall& w = d.walls[i];
    const std::string key = "walls[" + std::to_string(i) + "]";
    require(w.from.allFinite() && w.to.allFinite(), key + ".from/to", w.from.x(), "must be finite");
    require(w.from.cwiseAbs().maxCoeff() <= kWorldExtent && w.to.cwiseAbs().maxCoeff() <= kWorldExtent, key + ".from/to",
            w.from.cwiseAbs().maxCoeff() > kWorldExtent ? w.from.x() : w.to.x(),
            "must lie in the world extent |x|, |y| <= " + short_number(kWorldExtent) + " m");
    require(w.gaps.size() <= 1000, key + ".gaps", static_cast<double>(w.gaps.size()), "at most 1000 gaps per wall");
    require((w.to - w.from).norm() > 0.0, key + ".to", w.to.x(), "must differ from " + key + ".from");
    for (std::size_t g = 0; g < w.gaps.size(); ++g) {
      const std::string gk = key + ".gaps[" + std::to_string(g) + "]";
      require(w.gaps[g].at >= 0.0 && w.gaps[g].at <= 1.0, gk + ".at", w.gaps[g].at, "must be in [0, 1]");
      require(w.gaps[g].width > 0.0 && std::isfinite(w.gaps[g].width), gk + ".width", w.gaps[g].width,
              "must be finite and > 0");
    }
    require(w.random_gaps >= 0 && w.random_gaps <= 1000, key + ".random_gaps", w.random_gaps, "must be in [0, 1000]");
    require(w.random_gap_width_min > 0.0, key + ".random_gap_width_min", w.random_gap_width_min, "must be > 0");
    require(w.random_gap_width_max >= w.random_gap_width_min && std::isfinite(w.random_gap_width_max),
            key + ".random_gap_width_max", w.random_gap_width_max,
            "must be finite and >= random_gap_width_min = " + short_number(w.random_gap_width_min));
  }
}

// ---- generators ----------------------------------------------------------------------------

ClutterResult generate_uniform_clutter(const UniformClutterDef& d, std::span<const KeepOut> keep_out,
                                       std::uint64_t seed) {
  validate(d);
  validate_keep_out(keep_out);
  Rng rng(seed);
  const double area = region_area(d.region);
  const double target = d.density * area;
  double min_shape = std::numeric_limits<double>::infinity();
  if (d.box_fraction < 1.0) min_shape = std::min(min_shape, kPi * d.radius_min * d.radius_min);
  if (d.box_fraction > 0.0) min_shape = std::min(min_shape, 4.0 * d.half_extent_min * d.half_extent_min);
  const double cell = 2.0 * std::max(d.radius_max, d.half_extent_max * std::numbers::sqrt2) + d.min_gap;
  Placed placed(d.region, cell);
  double placed_area = 0.0;
  long attempts = 0;
  while (attempts < d.max_attempts && target - placed_area > 0.5 * min_shape) {
    ++attempts;
    const double remaining = target - placed_area;
    const bool is_box = rng.uniform() < d.box_fraction;
    ObstacleDef o;
    if (is_box) {
      double hx = rng.uniform(d.half_extent_min, d.half_extent_max);
      double hy = rng.uniform(d.half_extent_min, d.half_extent_max);
      const double angle = rng.uniform(0.0, kPi);
      if (4.0 * hx * hy > remaining) {  // shrink the last boxes towards the target
        const double s = std::max({std::sqrt(remaining / (4.0 * hx * hy)), d.half_extent_min / hx, d.half_extent_min / hy});
        hx *= s;
        hy *= s;
      }
      const double ex = std::abs(std::cos(angle)) * hx + std::abs(std::sin(angle)) * hy;
      const double ey = std::abs(std::sin(angle)) * hx + std::abs(std::cos(angle)) * hy;
      const double ux = rng.uniform(), uy = rng.uniform();
      if (2.0 * ex > d.region.max.x() - d.region.min.x() || 2.0 * ey > d.region.max.y() - d.region.min.y()) continue;
      o = make_box({d.region.min.x() + ex + ux * (d.region.max.x() - d.region.min.x() - 2.0 * ex),
                    d.region.min.y() + ey + uy * (d.region.max.y() - d.region.min.y() - 2.0 * ey)},
                   {hx, hy}, angle);
    } else {
      double r = rng.uniform(d.radius_min, d.radius_max);
      if (kPi * r * r > remaining) r = std::max(std::sqrt(remaining / kPi), d.radius_min);
      const double ux = rng.uniform(), uy = rng.uniform();
      if (2.0 * r > d.region.max.x() - d.region.min.x() || 2.0 * r > d.region.max.y() - d.region.min.y()) continue;
      o = make_circle({d.region.min.x() + r + ux * (d.region.max.x() - d.region.min.x() - 2.0 * r),
                       d.region.min.y() + r + uy * (d.region.max.y() - d.region.min.y() - 2.0 * r)},
                      r);
    }
    if (!clear_of_keep_out(o, keep_out) || !placed.clear(o, d.min_gap)) continue;
    placed.add(o);
    placed_area += obstacle_area(o);
    check_count(placed.items().size());
  }
  ClutterResult res;
  res.obstacles = std::move(placed.items());
  res.requested_density = d.density;
  res.achieved_density = placed_area / area;
  res.attempts = attempts;
  res.met = target - placed_area <= 0.5 * min_shape * (1.0 + 1e-12);
  res.message = density_message("uniform clutter", res.achieved_density, d.density, attempts, res.obstacles.size());
  return res;
}

ClutterResult generate_forest(const ForestClutterDef& d, std::span<const KeepOut> keep_out, std::uint64_t seed) {
  validate(d);
  validate_keep_out(keep_out);
  Rng rng(seed);
  const double area = region_area(d.region);
  const double target = d.saturate ? area : d.density * area;
  const double min_shape = kPi * d.radius_min * d.radius_min;
  Placed placed(d.region, 2.0 * d.radius_max + d.min_gap);
  double placed_area = 0.0;
  long attempts = 0, failures = 0;
  const Vec2 size = d.region.max - d.region.min;
  while (true) {
    if (d.saturate ? failures >= d.max_attempts : (attempts >= d.max_attempts || target - placed_area <= 0.5 * min_shape))
      break;
    ++attempts;
    double r = rng.uniform(d.radius_min, d.radius_max);
    if (!d.saturate && kPi * r * r > target - placed_area) r = std::max(std::sqrt((target - placed_area) / kPi), d.radius_min);
    const double ux = rng.uniform(), uy = rng.uniform();
    if (2.0 * r > size.x() || 2.0 * r > size.y()) {
      ++failures;
      continue;
    }
    const ObstacleDef o = make_circle(
        {d.region.min.x() + r + ux * (size.x() - 2.0 * r), d.region.min.y() + r + uy * (size.y() - 2.0 * r)}, r);
    if (!clear_of_keep_out(o, keep_out) || !placed.clear(o, d.min_gap)) {
      ++failures;
      continue;
    }
    failures = 0;
    placed.add(o);
    placed_area += obstacle_area(o);
    check_count(placed.items().size());
  }
  ClutterResult res;
  res.obstacles = std::move(placed.items());
  res.achieved_density = placed_area / area;
  res.attempts = attempts;
  if (d.saturate) {
    res.requested_density = 0.0;
    res.met = true;
    char buf[200];
    std::snprintf(buf, sizeof buf, "forest: saturated at density %.3f after %ld attempts (%zu trunks)",
                  res.achieved_density, attempts, res.obstacles.size());
    res.message = buf;
  } else {
    res.requested_density = d.density;
    res.met = target - placed_area <= 0.5 * min_shape * (1.0 + 1e-12);
    res.message = density_message("forest", res.achieved_density, d.density, attempts, res.obstacles.size());
  }
  return res;
}

ClutterResult generate_corridor(const CorridorClutterDef& d, std::span<const KeepOut> keep_out, std::uint64_t seed) {
  validate(d);
  validate_keep_out(keep_out);
  Rng rng(seed);
  ClutterResult res;
  double placed_area = 0.0;
  int cuts = 0, missing_gaps = 0;
  const double t2 = 0.5 * d.thickness;
  for (const ClutterWall& w : d.walls) {
    const double len = (w.to - w.from).norm();
    const Vec2 u = (w.to - w.from) / len, n = perp_ccw(u);
    std::vector<std::pair<double, double>> open;  // openings along the centre line (m from `from`)
    for (const WallGap& g : w.gaps) open.emplace_back(g.at * len - 0.5 * g.width, g.at * len + 0.5 * g.width);
    for (int k = 0; k < w.random_gaps; ++k) {
      bool placed_gap = false;
      for (long a = 0; a < d.max_attempts && !placed_gap; ++a) {
        ++res.attempts;
        const double width = rng.uniform(w.random_gap_width_min, w.random_gap_width_max);
        if (width >= len) continue;
        const double c = rng.uniform(0.5 * width, len - 0.5 * width);
        const std::pair<double, double> iv{c - 0.5 * width, c + 0.5 * width};
        const bool overlaps = std::any_of(open.begin(), open.end(),
                                          [&](const auto& o) { return iv.first < o.second && o.first < iv.second; });
        if (overlaps) continue;
        open.push_back(iv);
        placed_gap = true;
      }
      if (!placed_gap) ++missing_gaps;
    }
    // Sort the requested openings; keep-outs add more.
    std::sort(open.begin(), open.end());
    const std::vector<std::pair<double, double>> requested = open;
    for (const KeepOut& k : keep_out) {
      const Vec2 rel = k.center - w.from;
      const double sc = rel.dot(u), dy = std::max(0.0, std::abs(rel.dot(n)) - t2);
      if (dy >= k.radius) continue;
      const double half = std::sqrt(k.radius * k.radius - dy * dy);
      const std::pair<double, double> iv{sc - half, sc + half};
      if (iv.second <= 0.0 || iv.first >= len) continue;
      const bool covered = std::any_of(requested.begin(), requested.end(),
                                       [&](const auto& o) { return o.first <= iv.first && iv.second <= o.second; });
      if (!covered) ++cuts;
      open.push_back(iv);
    }
    std::sort(open.begin(), open.end());
    double s = 0.0;  // solid pieces: [0, len] minus the union of openings
    auto emit = [&](double a, double b) {
      if (b - a <= 1e-9) return;
      ObstacleDef o = make_box(w.from + u * (0.5 * (a + b)), {0.5 * (b - a), t2}, std::atan2(u.y(), u.x()));
      placed_area += obstacle_area(o);
      res.obstacles.push_back(std::move(o));
    };
    for (const auto& [a, b] : open) {
      if (a > s) emit(s, std::min(a, len));
      s = std::max(s, b);
      if (s >= len) break;
    }
    if (s < len) emit(s, len);
  }
  res.achieved_density = placed_area / region_area(d.region);
  res.met = cuts == 0 && missing_gaps == 0;
  char buf[240];
  std::snprintf(buf, sizeof buf, "corridor: %zu wall boxes in %zu walls, density %.3f; %d keep-out cuts, %d random gaps not placed",
                res.obstacles.size(), d.walls.size(), res.achieved_density, cuts, missing_gaps);
  res.message = buf;
  return res;
}

// ---- JSON ----------------------------------------------------------------------------------

namespace {

using nlohmann::json;

// One JsonReader per spec (path "clutter", messages "clutter: key 'clutter.x' = v: rule"; null is the
// default); the public functions throw its errors as std::invalid_argument.
JsonReader spec_reader(const json& spec) { return JsonReader(spec, "clutter", "clutter", kGeneratorDialect); }

ClutterRegion read_region(JsonReader& k, const ClutterRegion& def) {
  auto r = k.object("region");
  if (!r) return def;
  ClutterRegion out;
  out.min = r->vec2("min", def.min, kWorldExtent);
  out.max = r->vec2("max", def.max, kWorldExtent);
  r->finish();
  return out;
}

void check_type(JsonReader& k, const char* expected) {
  const json* t = k.raw("type");
  if (t && (!t->is_string() || t->get<std::string>() != expected))
    k.fail("type", *t, std::string("expected \"") + expected + "\"");
}

// The keys uniform and forest clutter share (the two Defs name them alike).
template <class Def>
void read_scattered(JsonReader& k, Def& d) {
  d.region = read_region(k, d.region);
  d.density = k.number("density", d.density);
  d.radius_min = k.number("radius_min", d.radius_min);
  d.radius_max = k.number("radius_max", d.radius_max);
  d.min_gap = k.number("min_gap", d.min_gap);
  d.max_attempts = k.integer("max_attempts", d.max_attempts, 1, kMaxAttempts);
}
UniformClutterDef parse_uniform(JsonReader& k) {
  UniformClutterDef d = DefaultUniformClutterDef();
  read_scattered(k, d);
  d.box_fraction = k.number("box_fraction", d.box_fraction);
  d.half_extent_min = k.number("half_extent_min", d.half_extent_min);
  d.half_extent_max = k.number("half_extent_max", d.half_extent_max);
  return d;
}
ForestClutterDef parse_forest(JsonReader& k) {
  ForestClutterDef d = DefaultForestClutterDef();
  read_scattered(k, d);
  d.saturate = k.boolean("saturate", d.saturate);
  return d;
}
ClutterWall parse_wall(JsonReader& w) {
  ClutterWall cw;
  cw.from = w.vec2("from", cw.from, kWorldExtent);
  cw.to = w.vec2("to", cw.to, kWorldExtent);
  cw.random_gaps = static_cast<int>(w.integer("random_gaps", cw.random_gaps, 0, 1000));
  cw.random_gap_width_min = w.number("random_gap_width_min", cw.random_gap_width_min);
  cw.random_gap_width_max = w.number("random_gap_width_max", cw.random_gap_width_max);
  if (auto gaps = w.objects("gaps", "must be an array of {\"at\", \"width\"}"))
    for (JsonReader& gk : *gaps) {
      WallGap wg;
      wg.at = gk.number("at", wg.at);
      wg.width = gk.number("width", wg.width);
      gk.finish();
      cw.gaps.push_back(wg);
    }
  w.finish();
  return cw;
}
CorridorClutterDef parse_corridor(JsonReader& k) {
  CorridorClutterDef d = DefaultCorridorClutterDef();
  d.region = read_region(k, d.region);
  d.thickness = k.number("thickness", d.thickness);
  d.max_attempts = k.integer("max_attempts", d.max_attempts, 1, kMaxAttempts);
  auto walls = k.objects("walls", "must be an array of walls");
  if (walls) {
    d.walls.clear();
    for (JsonReader& w : *walls) d.walls.push_back(parse_wall(w));
  }
  if (auto ck = k.object("corridor")) {  // convenience: two parallel walls
    const Vec2 from = ck->vec2("from", {d.region.min.x(), 0.0}, kWorldExtent);
    const Vec2 to = ck->vec2("to", {d.region.max.x(), 0.0}, kWorldExtent);
    const double width = ck->number("width", 2.0);
    ck->finish();
    if (!walls) d.walls.clear();
    for (const ClutterWall& w : CorridorWalls(from, to, width)) d.walls.push_back(w);
  }
  return d;
}

template <class Def>
Def def_from_json(const json& spec, const char* type, Def (*parse)(JsonReader&)) {
  return rethrow_as_invalid_argument([&] {
    JsonReader k = spec_reader(spec);
    check_type(k, type);
    k.raw("seed");
    Def d = parse(k);
    k.finish();
    return d;
  });
}

}  // namespace

UniformClutterDef uniform_clutter_from_json(const json& spec) { return def_from_json(spec, "uniform", parse_uniform); }
ForestClutterDef forest_clutter_from_json(const json& spec) { return def_from_json(spec, "forest", parse_forest); }
CorridorClutterDef corridor_clutter_from_json(const json& spec) {
  return def_from_json(spec, "corridor", parse_corridor);
}

ClutterResult generate_clutter(const json& spec, std::span<const KeepOut> keep_out, std::uint64_t seed) {
  const std::string rule = "must be \"uniform\", \"forest\" or \"corridor\"";
  const std::string type = rethrow_as_invalid_argument([&] {
    JsonReader k = spec_reader(spec);
    const json* t = k.raw("type");
    if (!t) k.fail_rule("key 'clutter.type' is required: " + rule);
    if (!t->is_string()) k.fail("type", *t, rule);
    if (const json* s = k.raw("seed")) {
      if (!s->is_number_integer() || (!s->is_number_unsigned() && s->get<long long>() < 0))
        k.fail("seed", *s, "must be a non-negative integer");
      seed = s->get<std::uint64_t>();
    }
    return t->get<std::string>();
  });
  if (type == "uniform") return generate_uniform_clutter(uniform_clutter_from_json(spec), keep_out, seed);
  if (type == "forest") return generate_forest(forest_clutter_from_json(spec), keep_out, seed);
  if (type == "corridor") return generate_corridor(corridor_clutter_from_json(spec), keep_out, seed);
  bad("clutter.type", json(type).dump(), rule);
}

}  // namespace flockbox
