#include "scenario/reachability.hpp"

#include "scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include "scenario/clutter_generator.hpp"

namespace flockbox {
namespace {

// Centre and radius of a disc that contains the obstacle.
void bounding_disc(const ObstacleDef& o, Vec2& c, double& r) {
  if (o.kind == ObstacleDef::Kind::kCircle) {
    c = o.center;
    r = o.radius;
  } else if (o.kind == ObstacleDef::Kind::kBox) {
    c = o.center;
    r = o.half_extents.norm();
  } else {
    c = Vec2::Zero();
    for (const Vec2& v : o.vertices) c += v;
    c /= static_cast<double>(std::max<std::size_t>(1, o.vertices.size()));
    r = 0.0;
    for (const Vec2& v : o.vertices) r = std::max(r, (v - c).norm());
  }
}

}  // namespace

Reachability disc_reachable(std::span<const ObstacleDef> obstacles, const ArenaDef& arena, double radius,
                            const Vec2& start, const Vec2& goal, double tolerance, const ReachabilityDef& def) {
  Reachability out;
  out.cell = def.cell > 0.0 ? def.cell : 0.5 * radius;
  const double h = out.cell;
  Vec2 lo = start.cwiseMin(goal), hi = start.cwiseMax(goal);
  for (const ObstacleDef& o : obstacles) {
    Vec2 c;
    double r = 0.0;
    bounding_disc(o, c, r);
    lo = lo.cwiseMin(c - Vec2::Constant(r));
    hi = hi.cwiseMax(c + Vec2::Constant(r));
  }
  // A free ring around everything (2 radii + 2 cells) keeps "around the clutter" paths on the grid.
  lo -= Vec2::Constant(2.0 * radius + 2.0 * h);
  hi += Vec2::Constant(2.0 * radius + 2.0 * h);
  if (arena.enabled) {
    lo = lo.cwiseMax(Vec2(arena.xmin, arena.ymin));
    hi = hi.cwiseMin(Vec2(arena.xmax, arena.ymax));
  }
  const long nx = static_cast<long>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const long ny = static_cast<long>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  if (!(nx > 0 && ny > 0) || nx * ny > def.max_cells) return out;
  auto centre = [&](long ix, long iy) { return Vec2(lo.x() + static_cast<double>(ix) * h, lo.y() + static_cast<double>(iy) * h); };
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(nx * ny), 0);
  if (arena.enabled)
    for (long iy = 0; iy < ny; ++iy)
      for (long ix = 0; ix < nx; ++ix) {
        const Vec2 p = centre(ix, iy);
        if (p.x() - radius < arena.xmin || p.x() + radius > arena.xmax || p.y() - radius < arena.ymin ||
            p.y() + radius > arena.ymax)
          blocked[static_cast<std::size_t>(iy * nx + ix)] = 1;
      }
  for (const ObstacleDef& o : obstacles) {
    Vec2 c;
    double r = 0.0;
    bounding_disc(o, c, r);
    const double reach = r + radius;
    const long x0 = std::max(0L, static_cast<long>(std::floor((c.x() - reach - lo.x()) / h)));
    const long x1 = std::min(nx - 1, static_cast<long>(std::ceil((c.x() + reach - lo.x()) / h)));
    const long y0 = std::max(0L, static_cast<long>(std::floor((c.y() - reach - lo.y()) / h)));
    const long y1 = std::min(ny - 1, static_cast<long>(std::ceil((c.y() + reach - lo.y()) / h)));
    for (long iy = y0; iy <= y1; ++iy)
      for (long ix = x0; ix <= x1; ++ix) {
        std::uint8_t& b = blocked[static_cast<std::size_t>(iy * nx + ix)];
        if (!b && obstacle_clearance(o, KeepOut{centre(ix, iy), radius}) < 0.0) b = 1;
      }
  }
  // Breadth-first search from the free cells nearest the start (within one cell of it).
  std::vector<std::uint8_t> seen(blocked.size(), 0);
  std::deque<long> queue;
  const long sx = std::lround((start.x() - lo.x()) / h), sy = std::lround((start.y() - lo.y()) / h);
  for (long dy = -1; dy <= 1; ++dy)
    for (long dx = -1; dx <= 1; ++dx) {
      const long x = sx + dx, y = sy + dy;
      if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
      const long k = y * nx + x;
      if (!blocked[static_cast<std::size_t>(k)] && !seen[static_cast<std::size_t>(k)]) {
        seen[static_cast<std::size_t>(k)] = 1;
        queue.push_back(k);
      }
    }
  if (queue.empty()) return out;
  const double reach = std::max(tolerance, h);
  out.decided = true;
  out.reachable = false;
  while (!queue.empty()) {
    const long k = queue.front();
    queue.pop_front();
    ++out.free_cells;
    const long x = k % nx, y = k / nx;
    if ((centre(x, y) - goal).norm() <= reach) {
      out.reachable = true;
      return out;
    }
    const long next[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& q : next) {
      if (q[0] < 0 || q[1] < 0 || q[0] >= nx || q[1] >= ny) continue;
      const std::size_t m = static_cast<std::size_t>(q[1] * nx + q[0]);
      if (blocked[m] || seen[m]) continue;
      seen[m] = 1;
      queue.push_back(static_cast<long>(m));
    }
  }
  return out;
}

Reachability source_reachability(const Scenario& s) {
  if (s.initial.empty()) return {};
  const Vec2 start = s.initial.at(static_cast<std::size_t>(s.leader)).p;
  return disc_reachable(s.obstacles, s.arena, s.radius, start, s.field.center, s.source_tolerance);
}

}  // namespace flockbox
