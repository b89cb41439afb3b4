#include "scenario/occupancy_map.hpp"

#include <png.h>

// The pieces are validated exactly (try_partition) in every build. CGAL's own partition postcondition,
// compiled in only without NDEBUG, rejects optimal partitions whose degenerate pieces remove_collinear
// repairs: with it the pieces would depend on the build type (the sanitizer build found it).
#define CGAL_PARTITION_NO_POSTCONDITIONS
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/assertions.h>
#include <CGAL/Partition_traits_2.h>
#include <CGAL/partition_2.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <iterator>
#include <list>
#include <set>
#include <sstream>
#include <stdexcept>

#include "scenario/input_limits.hpp"
#include "scenario/json_reader.hpp"

namespace flockbox {
namespace {

// Geometry on the pixel grid in exact integer units of 1/kSub pixel, y up from the image bottom.
constexpr std::int64_t kSub = 8;
constexpr std::int64_t kChamfer = 2;  // saddle chamfer leg: 1/4 px
// Box2D rejects edges shorter than 2·b2_linearSlop (1 cm) and nearly straight corners (world_defs.cpp).
constexpr double kMinEdge = 0.0105;   // m
constexpr double kMinTurnSin = 2e-5;
struct P {
  std::int64_t x, y;
  bool operator==(const P&) const = default;
};
using Loop = std::vector<P>;

std::int64_t orient(const P& a, const P& b, const P& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}
std::int64_t area2(const Loop& l) {
  std::int64_t s = 0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    const P& a = l[i];
    const P& b = l[(i + 1) % l.size()];
    s += a.x * b.y - a.y * b.x;
  }
  return s;
}
bool on_segment(const P& a, const P& b, const P& p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
int sgn(std::int64_t v) { return (v > 0) - (v < 0); }
// Closed segments intersect (touching counts).
bool segments_meet(const P& a, const P& b, const P& c, const P& d) {
  const int o1 = sgn(orient(a, b, c)), o2 = sgn(orient(a, b, d)), o3 = sgn(orient(c, d, a)), o4 = sgn(orient(c, d, b));
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) || (o3 == 0 && on_segment(c, d, a)) ||
         (o4 == 0 && on_segment(c, d, b));
}

bool is_simple_ccw(const Loop& l) {
  const std::size_t n = l.size();
  if (n < 3 || area2(l) <= 0) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const P& a = l[i];
    const P& b = l[(i + 1) % n];
    if (a == b) return false;
    const P& c = l[(i + 2) % n];  // adjacent edge must not fold back
    if (orient(a, b, c) == 0 && (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y) < 0) return false;
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (segments_meet(a, b, l[j], l[(j + 1) % n])) return false;
    }
  }
  return true;
}

Loop remove_collinear(Loop l) {
  bool changed = true;
  while (changed && l.size() >= 3) {
    changed = false;
    Loop out;
    const std::size_t n = l.size();
    for (std::size_t i = 0; i < n; ++i) {
      const P& prev = out.empty() ? l[(i + n - 1) % n] : out.back();
      if (l[i] == prev || orient(prev, l[i], l[(i + 1) % n]) == 0) {
        changed = true;
        continue;
      }
      out.push_back(l[i]);
    }
    l = std::move(out);
  }
  return l;
}

double segment_distance(const P& p, const P& a, const P& b) {
  const double ax = static_cast<double>(a.x), ay = static_cast<double>(a.y);
  const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
  const double px = static_cast<double>(p.x) - ax, py = static_cast<double>(p.y) - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - t * dx, py - t * dy);
}

// Douglas–Peucker on a closed loop, anchored at its lowest-left vertex and the vertex farthest from it.
Loop douglas_peucker(const Loop& l, double tol) {
  const std::size_t n = l.size();
  if (n <= 3 || tol <= 0.0) return l;
  std::size_t i0 = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (l[i].y < l[i0].y || (l[i].y == l[i0].y && l[i].x < l[i0].x)) i0 = i;
  std::size_t i1 = i0;
  double far = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::hypot(static_cast<double>(l[i].x - l[i0].x), static_cast<double>(l[i].y - l[i0].y));
    if (d > far) far = d, i1 = i;
  }
  std::vector<char> keep(n, 0);
  keep[i0] = keep[i1] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{i0, i1}, {i1, i0}};  // forward chains a → b
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double best = -1.0;
    std::size_t k = a;
    for (std::size_t i = (a + 1) % n; i != b; i = (i + 1) % n) {
      const double d = segment_distance(l[i], l[a], l[b]);
      if (d > best) best = d, k = i;
    }
    if (k != a && best > tol) {
      keep[k] = 1;
      stack.push_back({a, k});
      stack.push_back({k, b});
    }
  }
  Loop out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(l[i]);
  return out;
}

// Simplify while keeping the loop simple and CCW; halve the tolerance on failure, else keep it exact.
Loop simplify_valid(const Loop& exact, double tol) {
  for (int attempt = 0; attempt < 10 && tol > 0.0; ++attempt, tol *= 0.5) {
    Loop s = remove_collinear(douglas_peucker(exact, tol));
    if (s.size() == exact.size()) return exact;
    if (is_simple_ccw(s)) return s;
  }
  return exact;
}

constexpr int kDx[4] = {1, 0, -1, 0};  // R, U, L, D (counter-clockwise)
constexpr int kDy[4] = {0, 1, 0, -1};

// Boundary loops of the dark pixels of a mask (w x h, y up), dark on the left: outer CCW, holes CW.
std::vector<Loop> trace(const std::vector<std::uint8_t>& mask, int w, int h, std::int64_t ox, std::int64_t oy) {
  auto dark = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && mask[static_cast<std::size_t>(y) * w + x]; };
  const int vw = w + 1;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(vw) * (h + 1), 0), used(out.size(), 0);
  auto vid = [&](int x, int y) { return static_cast<std::size_t>(y) * vw + x; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!dark(x, y)) continue;
      if (!dark(x, y - 1)) out[vid(x, y)] |= 1 << 0;
      if (!dark(x + 1, y)) out[vid(x + 1, y)] |= 1 << 1;
      if (!dark(x, y + 1)) out[vid(x + 1, y + 1)] |= 1 << 2;
      if (!dark(x - 1, y)) out[vid(x, y + 1)] |= 1 << 3;
    }
  std::vector<Loop> loops;
  for (int y0 = 0; y0 <= h; ++y0)
    for (int x0 = 0; x0 <= w; ++x0)
      for (int d0 = 0; d0 < 4; ++d0) {
        if (!(out[vid(x0, y0)] >> d0 & 1) || (used[vid(x0, y0)] >> d0 & 1)) continue;
        Loop loop;
        int x = x0, y = y0, d = d0;
        do {
          used[vid(x, y)] |= static_cast<std::uint8_t>(1 << d);
          x += kDx[d];
          y += kDy[d];
          const std::uint8_t o = out[vid(x, y)];
          int nd = -1;
          for (int turn : {1, 0, 3})  // left (hug the dark pixel), straight, right
            if (o >> ((d + turn) % 4) & 1) {
              nd = (d + turn) % 4;
              break;
            }
          if (nd < 0) throw std::logic_error("occupancy_map: broken pixel outline");
          const P v{(ox + x) * kSub, (oy + y) * kSub};
          if (std::popcount(o) == 2) {  // saddle: chamfer so the two outlines do not touch
            loop.push_back({v.x - kChamfer * kDx[d], v.y - kChamfer * kDy[d]});
            loop.push_back({v.x + kChamfer * kDx[nd], v.y + kChamfer * kDy[nd]});
          } else {
            loop.push_back(v);
          }
          d = nd;
        } while (!(x == x0 && y == y0 && d == d0));
        loops.push_back(remove_collinear(std::move(loop)));
      }
  return loops;
}

// Drops vertices of a strictly convex CCW piece until Box2D accepts it (edges ≥ min_edge units,
// turns with sin > kMinTurnSin). Removing a vertex keeps convexity; returns the doubled area lost.
std::int64_t box2d_clean(Loop& q, double min_edge) {
  const std::int64_t before = area2(q);
  auto len = [](const P& a, const P& b) { return std::hypot(static_cast<double>(b.x - a.x), static_cast<double>(b.y - a.y)); };
  bool changed = true;
  while (changed && q.size() >= 3) {
    changed = false;
    const std::size_t n = q.size();
    for (std::size_t i = 0; i < n && !changed; ++i) {
      const P& a = q[(i + n - 1) % n];
      const P& b = q[i];
      const P& c = q[(i + 1) % n];
      const double sin_turn = static_cast<double>(orient(a, b, c)) / (len(a, b) * len(b, c));
      if (len(b, c) < min_edge) {  // drop whichever end of the short edge loses less area
        const P& d = q[(i + 2) % n];
        const std::size_t drop = orient(a, b, c) <= orient(b, c, d) ? i : (i + 1) % n;
        q.erase(q.begin() + static_cast<std::ptrdiff_t>(drop));
        changed = true;
      } else if (sin_turn <= kMinTurnSin) {
        q.erase(q.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  if (q.size() < 3) {
    q.clear();
    return before;
  }
  return before - area2(q);
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Partition_traits_2<K>;

enum class Partition { kOptimal, kApprox, kGreene };

// Convex pieces from one CGAL partition algorithm; empty when the result fails our exact check
// (optimal_convex_partition_2 can return non-convex pieces when a diagonal is collinear with edges).
std::vector<Loop> try_partition(const Loop& l, Partition algo) {
  Traits::Polygon_2 poly;
  for (const P& p : l) poly.push_back(Traits::Point_2(static_cast<double>(p.x), static_cast<double>(p.y)));
  std::list<Traits::Polygon_2> parts;
  auto out = std::back_inserter(parts);
  try {
    if (algo == Partition::kOptimal) CGAL::optimal_convex_partition_2(poly.vertices_begin(), poly.vertices_end(), out);
    if (algo == Partition::kApprox) CGAL::approx_convex_partition_2(poly.vertices_begin(), poly.vertices_end(), out);
    if (algo == Partition::kGreene) CGAL::greene_approx_convex_partition_2(poly.vertices_begin(), poly.vertices_end(), out);
  } catch (const CGAL::Failure_exception&) {
    // A CGAL check that fails (compiled in without NDEBUG only): as for pieces that fail the exact
    // check below, this algorithm's result is not used and the next one is tried.
    return {};
  }
  std::vector<Loop> pieces;
  std::int64_t total = 0;
  for (const auto& part : parts) {
    Loop q;
    for (auto it = part.vertices_begin(); it != part.vertices_end(); ++it)
      q.push_back({static_cast<std::int64_t>(std::llround(it->x())), static_cast<std::int64_t>(std::llround(it->y()))});
    q = remove_collinear(std::move(q));
    if (q.size() < 3) continue;
    if (area2(q) < 0) std::reverse(q.begin(), q.end());
    for (std::size_t i = 0; i < q.size(); ++i)
      if (orient(q[i], q[(i + 1) % q.size()], q[(i + 2) % q.size()]) <= 0) return {};
    total += area2(q);
    pieces.push_back(std::move(q));
  }
  if (total != area2(l)) return {};
  return pieces;
}

std::vector<Loop> convex_pieces(const Loop& l) {
  std::vector<Loop> cvx;
  if (l.size() <= 24) cvx = try_partition(l, Partition::kOptimal);
  if (cvx.empty()) cvx = try_partition(l, Partition::kApprox);
  if (cvx.empty()) cvx = try_partition(l, Partition::kGreene);
  if (cvx.empty()) throw std::logic_error("occupancy_map: no CGAL convex partition passed the exact check");
  std::vector<Loop> pieces;
  for (Loop& q : cvx) {
    while (q.size() > static_cast<std::size_t>(kMaxPolygonVertices)) {  // fan split keeps convexity
      pieces.emplace_back(q.begin(), q.begin() + kMaxPolygonVertices);
      Loop rest{q.front()};
      rest.insert(rest.end(), q.begin() + kMaxPolygonVertices - 1, q.end());
      q = std::move(rest);
    }
    pieces.push_back(std::move(q));
  }
  return pieces;
}

[[noreturn]] void bad(const std::string& key, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("map: key '" + key + "' = " + value + ": " + rule);
}

}  // namespace

OccupancyMapDef DefaultOccupancyMapDef() { return {}; }

void validate(const OccupancyMapDef& d) {
  if (!(d.metres_per_pixel > 0.0) || !std::isfinite(d.metres_per_pixel))
    bad("map.metres_per_pixel", short_number(d.metres_per_pixel), "must be finite and > 0");
  if (!(d.metres_per_pixel >= 1e-4 && d.metres_per_pixel <= 10.0))
    bad("map.metres_per_pixel", short_number(d.metres_per_pixel), "must be in [1e-4, 10] m/px");
  if (!d.origin.allFinite()) bad("map.origin", short_number(d.origin.x()) + ", " + short_number(d.origin.y()), "must be finite");
  if (!(d.origin.cwiseAbs().maxCoeff() <= kWorldExtent))
    bad("map.origin", short_number(d.origin.x()) + ", " + short_number(d.origin.y()),
        "must lie in the world extent |x|, |y| <= " + short_number(kWorldExtent) + " m");
  if (!(d.simplify_tolerance <= kWorldExtent))
    bad("map.simplify_tolerance", short_number(d.simplify_tolerance), "must be <= " + short_number(kWorldExtent) + " m");
  if (d.threshold < 1 || d.threshold > 255) bad("map.threshold", std::to_string(d.threshold), "must be in [1, 255]");
  if (!(d.simplify_tolerance >= 0.0) || !std::isfinite(d.simplify_tolerance))
    bad("map.simplify_tolerance", short_number(d.simplify_tolerance), "must be finite and >= 0");
}

OccupancyGrid load_occupancy_png(const std::string& path, int threshold, bool invert) {
  if (threshold < 1 || threshold > 255) bad("map.threshold", std::to_string(threshold), "must be in [1, 255]");
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    bad("map.path", "\"" + path + "\"", std::string("cannot read PNG: ") + img.message);
  if (static_cast<std::uint64_t>(img.width) * img.height > 4096ull * 4096ull) {
    const std::string size = std::to_string(img.width) + "x" + std::to_string(img.height);
    png_image_free(&img);
    bad("map.path", "\"" + path + "\"", "a " + size + " image: at most 4096x4096 pixels are read");
  }
  img.format = PNG_FORMAT_GA;
  std::vector<png_byte> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr)) {
    const std::string msg = img.message;
    png_image_free(&img);
    bad("map.path", "\"" + path + "\"", "cannot decode PNG: " + msg);
  }
  OccupancyGrid g;
  g.width = static_cast<int>(img.width);
  g.height = static_cast<int>(img.height);
  g.occupied.resize(static_cast<std::size_t>(g.width) * g.height);
  for (std::size_t i = 0; i < g.occupied.size(); ++i) {
    const bool opaque = buf[2 * i + 1] >= 128;
    const bool below = buf[2 * i] < threshold;
    g.occupied[i] = opaque && (invert ? !below : below);
  }
  return g;
}

OccupancyPolygons polygons_from_grid(const OccupancyGrid& grid, const OccupancyMapDef& def) {
  validate(def);
  if (grid.width < 1 || grid.height < 1 ||
      grid.occupied.size() != static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height))
    bad("map.grid", std::to_string(grid.width) + "x" + std::to_string(grid.height),
        "needs width, height >= 1 and width*height cells, got " + std::to_string(grid.occupied.size()));
  const int W = grid.width, H = grid.height;
  auto occ = [&](int x, int y) { return grid.at(x, H - 1 - y); };  // y up
  const double s = def.metres_per_pixel / static_cast<double>(kSub);
  const double tol = def.simplify_tolerance / def.metres_per_pixel * static_cast<double>(kSub);
  auto world = [&](const P& p) {
    return Vec2(def.origin.x() + static_cast<double>(p.x) * s, def.origin.y() + static_cast<double>(p.y) * s);
  };

  OccupancyPolygons res;
  std::vector<int> label(static_cast<std::size_t>(W) * H, -1);
  int next_label = 0;
  for (int sy = 0; sy < H; ++sy)
    for (int sx = 0; sx < W; ++sx) {
      if (!occ(sx, sy) || label[static_cast<std::size_t>(sy) * W + sx] >= 0) continue;
      // One 4-connected dark component.
      const int id = next_label++;
      std::vector<std::pair<int, int>> pix{{sx, sy}};
      label[static_cast<std::size_t>(sy) * W + sx] = id;
      int x0 = sx, x1 = sx, y0 = sy, y1 = sy;
      for (std::size_t i = 0; i < pix.size(); ++i) {
        const auto [x, y] = pix[i];
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        for (int d = 0; d < 4; ++d) {
          const int nx = x + kDx[d], ny = y + kDy[d];
          if (nx < 0 || ny < 0 || nx >= W || ny >= H || !occ(nx, ny)) continue;
          int& l = label[static_cast<std::size_t>(ny) * W + nx];
          if (l < 0) l = id, pix.emplace_back(nx, ny);
        }
      }
      res.dark_pixels += static_cast<long>(pix.size());
      // Local mask with a free 1-pixel border.
      const int w = x1 - x0 + 3, h = y1 - y0 + 3;
      std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
      for (const auto& [x, y] : pix) mask[static_cast<std::size_t>(y - y0 + 1) * w + (x - x0 + 1)] = 1;
      // Holes: free pixels not 8-connected to the border. Cut above each hole's lowest row.
      std::vector<std::uint8_t> outside(mask.size(), 0);
      std::deque<std::pair<int, int>> q{{0, 0}};
      outside[0] = 1;
      auto flood = [&](std::vector<std::uint8_t>& seen, std::deque<std::pair<int, int>>& queue, int& min_y) {
        while (!queue.empty()) {
          const auto [x, y] = queue.front();
          queue.pop_front();
          min_y = std::min(min_y, y);
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = x + dx, ny = y + dy;
              if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
              const std::size_t k = static_cast<std::size_t>(ny) * w + nx;
              if (mask[k] || seen[k]) continue;
              seen[k] = 1;
              queue.emplace_back(nx, ny);
            }
        }
      };
      int ignored = 0;
      flood(outside, q, ignored);
      std::set<int> cuts;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::size_t k = static_cast<std::size_t>(y) * w + x;
          if (mask[k] || outside[k]) continue;
          outside[k] = 1;
          std::deque<std::pair<int, int>> hq{{x, y}};
          int min_y = y;
          flood(outside, hq, min_y);
          cuts.insert(min_y + 1);
        }
      std::vector<int> bounds{0};
      bounds.insert(bounds.end(), cuts.begin(), cuts.end());
      bounds.push_back(h);
      for (std::size_t b = 0; b + 1 < bounds.size(); ++b) {
        std::vector<std::uint8_t> band(mask.size(), 0);
        for (int y = bounds[b]; y < bounds[b + 1]; ++y)
          for (int x = 0; x < w; ++x) band[static_cast<std::size_t>(y) * w + x] = mask[static_cast<std::size_t>(y) * w + x];
        for (const Loop& exact : trace(band, w, h, x0 - 1, y0 - 1)) {
          if (area2(exact) <= 0) throw std::logic_error("occupancy_map: a hole survived the band cuts");
          const Loop simple = simplify_valid(exact, tol);
          std::vector<Vec2> outline;
          for (const P& p : simple) outline.push_back(world(p));
          res.outline_area += 0.5 * static_cast<double>(area2(simple)) * s * s;
          res.outlines.push_back(std::move(outline));
          for (Loop& piece : convex_pieces(simple)) {
            const std::int64_t lost = box2d_clean(piece, kMinEdge / s);
            res.cleanup_area += 0.5 * static_cast<double>(lost) * s * s;
            if (piece.empty() || 0.5 * static_cast<double>(area2(piece)) * s * s < 1e-6) {
              if (!piece.empty()) res.cleanup_area += 0.5 * static_cast<double>(area2(piece)) * s * s;
              continue;
            }
            ObstacleDef o;
            o.kind = ObstacleDef::Kind::kPolygon;
            for (const P& p : piece) o.vertices.push_back(world(p));
            Vec2 c = Vec2::Zero();
            for (const Vec2& v : o.vertices) c += v;
            o.center = c / static_cast<double>(o.vertices.size());
            res.piece_area += 0.5 * static_cast<double>(area2(piece)) * s * s;
            res.obstacles.push_back(std::move(o));
          }
        }
      }
    }
  res.dark_area = static_cast<double>(res.dark_pixels) * def.metres_per_pixel * def.metres_per_pixel;
  return res;
}

OccupancyPolygons load_occupancy_map(const OccupancyMapDef& def) {
  validate(def);
  return polygons_from_grid(load_occupancy_png(def.path, def.threshold, def.invert), def);
}

OccupancyMapDef occupancy_map_def_from_json(const nlohmann::json& spec, const std::filesystem::path& base_dir) {
  OccupancyMapDef d = DefaultOccupancyMapDef();
  rethrow_as_invalid_argument([&] {
    // Messages "map: key 'map.x' = v: rule"; a null is refused like any value of the wrong type.
    JsonReader k(spec, "map", "map", kStrictDialect);
    const std::filesystem::path p = k.string("path", "");
    d.path = (p.is_relative() && !base_dir.empty() ? base_dir / p : p).string();
    d.metres_per_pixel = k.number("metres_per_pixel", d.metres_per_pixel);
    d.origin = k.vec2("origin", d.origin, kWorldExtent);
    d.threshold = static_cast<int>(k.integer("threshold", d.threshold, 1, 255));
    d.invert = k.boolean("invert", d.invert);
    d.simplify_tolerance = k.number("simplify_tolerance", d.simplify_tolerance);
    k.finish();
    if (d.path.empty()) k.fail_rule("key 'map.path' is required (a PNG path)");
  });
  validate(d);
  return d;
}

}  // namespace flockbox
