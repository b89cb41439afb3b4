#include "scenario/initial_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>
#include <numbers>
#include <sstream>

#include "core/random.hpp"
#include "scenario/certificate_room.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// A uniform hash grid over points (positions or gradients): every point within `cell` of a query lies in
// the query's cell or one of its 8 neighbours, so the start generator and its checks test only those
// candidates (O(n) at load instead of O(n^2): about 10 s at n = 10 000). The candidates are tested with
// the very predicates the all-pairs loops used, so the results (and the seeded starts) are unchanged.
class PointGrid {
 public:
  /// `reach`: the largest distance a query asks about. Non-finite points are never near anything (every
  /// comparison with NaN is false), so they are not stored.
  explicit PointGrid(double reach) : inv_(1.0 / (reach * (1.0 + 1e-9) + 1e-300)) {}
  void insert(const Vec2& p, int id) {
    if (p.allFinite()) cells_[key(cell(p.x()), cell(p.y()))].push_back(id);
  }
  /// Calls f(id) for every stored point in the 3 x 3 cells around p (a superset of those within reach).
  template <class F>
  void for_near(const Vec2& p, F&& f) const {
    if (!p.allFinite()) return;
    const std::int64_t cx = cell(p.x()), cy = cell(p.y());
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(cx + dx, cy + dy));
        if (it != cells_.end())
          for (const int id : it->second) f(id);
      }
  }

 private:
  double inv_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
  // Clamping is monotone, so two cells at most one apart stay at most one apart.
  std::int64_t cell(double x) const { return static_cast<std::int64_t>(std::floor(std::clamp(x * inv_, -1e9, 1e9))); }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xFFFFFFFFull);
  }
};

PointGrid grid_of(const std::vector<Vec2>& pts, double reach) {
  PointGrid grid(reach);
  for (size_t i = 0; i < pts.size(); ++i) grid.insert(pts[i], static_cast<int>(i));
  return grid;
}

// The first pair (i < j) in lexicographic order with near(i, j), where near implies |pts_i - pts_j| <= reach;
// (-1, -1) if none. The same pair the all-pairs loop finds first.
template <class Near>
std::pair<int, int> first_pair(const std::vector<Vec2>& pts, double reach, Near&& near) {
  const PointGrid grid = grid_of(pts, reach);
  const int n = static_cast<int>(pts.size());
  for (int i = 0; i < n; ++i) {
    int best = n;
    grid.for_near(pts[i], [&](int j) {
      if (j > i && j < best && near(i, j)) best = j;
    });
    if (best < n) return {i, best};
  }
  return {-1, -1};
}

// Connected components over mu_ij < r.
int count_components(const std::vector<Vec2>& g, double r) {
  const int n = static_cast<int>(g.size());
  const PointGrid grid = grid_of(g, r);
  std::vector<int> comp(n, -1);
  int c = 0;
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    comp[s] = c;
    stack.push_back(s);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      grid.for_near(g[i], [&](int j) {
        if (comp[j] < 0 && (g[i] - g[j]).norm() < r) {
          comp[j] = c;
          stack.push_back(j);
        }
      });
    }
    ++c;
  }
  return c;
}

}  // namespace

double distance_to_obstacle(const ObstacleDef& o, const Vec2& p) {
  switch (o.kind) {
    case ObstacleDef::Kind::kCircle:
      return (p - o.center).norm() - o.radius;
    case ObstacleDef::Kind::kBox: {
      const double c = std::cos(o.angle), s = std::sin(o.angle);
      const Vec2 d = p - o.center;
      const Vec2 local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
      const Vec2 q = local.cwiseAbs() - o.half_extents;
      const Vec2 qpos = q.cwiseMax(0.0);
      return qpos.norm() + std::min(std::max(q.x(), q.y()), 0.0);
    }
    case ObstacleDef::Kind::kPolygon: {
      const size_t m = o.vertices.size();
      double best = INFINITY;
      bool inside = true;
      for (size_t i = 0; i < m; ++i) {
        const Vec2& a = o.vertices[i];
        const Vec2& b = o.vertices[(i + 1) % m];
        const Vec2 e = b - a;
        const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (p - (a + t * e)).norm());
        if (e.x() * (p - a).y() - e.y() * (p - a).x() < 0) inside = false;  // CCW: left of every edge
      }
      return inside ? -best : best;
    }
  }
  return INFINITY;
}

namespace {

// The body of radius s.radius at p, `gap` apart from every obstacle and inside the arena.
bool body_clear(const Scenario& s, const Vec2& p, double gap) {
  for (const auto& o : s.obstacles)
    if (distance_to_obstacle(o, p) < s.radius + gap) return false;
  if (s.arena.enabled &&
      (p.x() - s.radius - gap < s.arena.xmin || p.x() + s.radius + gap > s.arena.xmax ||
       p.y() - s.radius - gap < s.arena.ymin || p.y() + s.radius + gap > s.arena.ymax))
    return false;
  return true;
}

// agents.random: a connected cluster grown from the leader. Each new agent is placed at a gradient distance
// in the band from a random placed agent, clear of all bodies, and (with a filter) keeping every new edge
// inside the band, below the upper clearance and, under a noise model, inside the certificate's room R5.
void draw_random_start(Scenario& s, const SignalField& field, const CertificateRoom& room) {
  const bool filtered = s.safety.traits().filters;
  const double band_lo = s.safety.d_r;
  Rng rng(s.seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
  const auto& R = s.random_init;
  const double A = field.curvature_upper(), B = field.curvature_lower();
  const double mu_lo = std::max(band_lo * 1.15, 1e-9);
  const double mu_hi = (s.graph == GraphMode::kComplete ? s.d_star * 2.0 : s.r) * 0.85;
  std::vector<Vec2> pos, grad;
  pos.reserve(s.n);
  grad.reserve(s.n);
  // Only placed agents closer than the body gap (positions) or than r, or mu_lo in a complete graph
  // (gradients), can reject or link a candidate.
  const double body_gap = 2 * s.radius + R.min_gap;
  PointGrid pos_grid(body_gap), grad_grid(std::max(s.r, mu_lo));
  int attempts = 0;
  while (static_cast<int>(pos.size()) < s.n) {
    if (++attempts > R.max_attempts)
      throw ScenarioError(s.source_file + ": key 'agents.random' = region [" + fmt(R.xmin) + ", " + fmt(R.ymin) + ", " +
                          fmt(R.xmax) + ", " + fmt(R.ymax) + "]: could place only " + std::to_string(pos.size()) +
                          " of " + std::to_string(s.n) + " agents after " + std::to_string(R.max_attempts) +
                          " attempts (connected start, no overlaps" + (filtered ? ", edges inside the band" : "") +
                          (room.active ? ", edges inside " + room.describe() : "") + "); enlarge the region or lower the count");
    Vec2 p;
    if (pos.empty()) {
      p = Vec2(rng.uniform(R.xmin, R.xmax), rng.uniform(R.ymin, R.ymax));
    } else {
      const Vec2& anchor = pos[rng.index(pos.size())];
      const double ang = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double d = rng.uniform(mu_lo / B, mu_hi / A);
      p = anchor + d * Vec2(std::cos(ang), std::sin(ang));
    }
    if (p.x() < R.xmin || p.x() > R.xmax || p.y() < R.ymin || p.y() > R.ymax) continue;
    if (!body_clear(s, p, R.min_gap)) continue;
    const Vec2 g = field.gradient(p);
    bool ok = true, linked = pos.empty();
    pos_grid.for_near(p, [&](int k) {
      if ((p - pos[k]).norm() < body_gap) ok = false;
    });
    if (!ok) continue;
    grad_grid.for_near(g, [&](int k) {
      const double mu = (g - grad[k]).norm();
      if (mu < s.r || s.graph == GraphMode::kComplete) {
        if (mu < s.r) linked = true;
        if (filtered && mu <= mu_lo) ok = false;
        if (filtered && mu < s.r && mu >= s.r - R.upper_clearance * (s.r - band_lo)) ok = false;
        if (room.active && mu < s.r && !room.contains(mu)) ok = false;
      }
    });
    if (!ok || !linked) continue;
    pos_grid.insert(p, static_cast<int>(pos.size()));
    grad_grid.insert(g, static_cast<int>(grad.size()));
    pos.push_back(p);
    grad.push_back(g);
  }
  s.initial.clear();
  for (int i = 0; i < s.n; ++i) {
    InitialAgentState st;
    st.p = pos[i];
    st.theta = rng.uniform(-std::numbers::pi, std::numbers::pi);
    st.v = R.max_speed > 0 ? rng.uniform(0.0, R.max_speed) : 0.0;
    s.initial.push_back(st);
  }
  // Agent 0 was the seed of the cluster; make it the leader's state so the leader has a neighbour.
  std::swap(s.initial[0], s.initial[s.leader]);
}

// No body overlaps an obstacle, the arena wall or another body.
void check_bodies(const Scenario& s) {
  const int n = s.n;
  std::vector<Vec2> p(n);
  for (int i = 0; i < n; ++i) {
    p[i] = s.initial[i].p;
    if (!body_clear(s, p[i], 0.0))
      throw ScenarioError(s.source_file + ": key 'agents.initial[" + std::to_string(i) + "]' = [" + fmt(p[i].x()) +
                          ", " + fmt(p[i].y()) + "]: agent body overlaps an obstacle or the arena wall");
  }
  const auto [i, j] = first_pair(p, 2 * s.radius, [&](int a, int b) { return (p[a] - p[b]).norm() < 2 * s.radius; });
  if (i >= 0)
    throw ScenarioError(s.source_file + ": key 'agents.initial' = agents " + std::to_string(i) + " and " +
                        std::to_string(j) + ": initial bodies overlap (centres " + fmt((p[i] - p[j]).norm()) +
                        " m apart, radii sum " + fmt(2 * s.radius) + " m)");
}

// Dynamic graph: connected, the leader has a neighbour and, with a filter, every edge is above d_r.
void check_initial_graph(const Scenario& s, const std::vector<Vec2>& g) {
  if (s.graph != GraphMode::kDynamic) return;
  const std::string& file = s.source_file;
  const int c = count_components(g, s.r);
  if (c != 1)
    throw ScenarioError(file + ": key 'agents.initial': the initial graph (mu_ij < r = " + fmt(s.r) + ") has " +
                        std::to_string(c) + " components; Theorems thm:ori_uncon_flock/thm:connectivity assume a connected start");
  bool has_nb = false;
  for (int j = 0; j < s.n; ++j)
    if (j != s.leader && (g[j] - g[s.leader]).norm() < s.r) has_nb = true;
  if (!has_nb)
    throw ScenarioError(file + ": key 'agents.leader' = " + std::to_string(s.leader) +
                        ": the leader has no neighbour at t = 0; the theorems assume it neighbours a follower");
  if (!s.safety.traits().filters) return;
  const auto [i, j] = first_pair(g, s.r, [&](int a, int b) {
    const double mu = (g[a] - g[b]).norm();
    return mu < s.r && mu <= s.safety.d_r;
  });
  if (i >= 0)
    throw ScenarioError(file + ": key 'agents.initial' = agents " + std::to_string(i) + " and " + std::to_string(j) +
                        ": initial mu_ij = " + fmt((g[i] - g[j]).norm()) + " <= d_r = " + fmt(s.safety.d_r) +
                        "; the CBF needs every initial edge inside d_r < mu < r (h > 0)");
}

// Assumption R5 of the robust certificate: every initial edge in the room. Never silent: an error naming
// the pair, or (safety.flockbox.robust.outside_room = "warn") a warning and truth.certificate says so.
void check_certificate_room(Scenario& s, const std::vector<Vec2>& g, const CertificateRoom& room) {
  if (!room.certified || s.graph != GraphMode::kDynamic) return;
  const auto [i, j] = first_pair(g, s.r, [&](int a, int b) {
    const double mu = (g[a] - g[b]).norm();
    return mu < s.r && !room.contains(mu);
  });
  if (i < 0) return;
  const std::string what = "agents " + std::to_string(i) + " and " + std::to_string(j) + ": initial mu_ij = " +
                           fmt((g[i] - g[j]).norm()) + " is outside the room the robust certificate needs, " + room.describe();
  if (s.safety.flockbox.robust.outside_room == SafetySpec::Flockbox::Robust::OutsideRoom::kError)
    throw ScenarioError(s.source_file + ": key 'agents.initial' = " + what +
                        "; move the agents, or set safety.flockbox.robust.outside_room = \"warn\" to run uncertified");
  s.certificate_start = what + "; the band is not certified for this run";
}

// The leader's first eq:SS command (v = k_v <o, grad J>, omega = -k_omega <o, grad J^perp>) must fit in one
// Box2D step with room to spare: a start far from the source would otherwise have the leader's
// commands held at the cap (StepCapStats) from its first step, unlike the law it is meant to run.
void check_leader_first_step(const Scenario& s, const SignalField& field) {
  const Vec2 p = s.initial[s.leader].p;
  const double g = field.gradient(p).norm();
  const double move = s.k_v * g * s.dt, turn = s.k_omega * g * s.dt;
  if (!(move <= 0.5 * kBox2dMaxTranslation && turn <= 0.5 * kBox2dMaxRotation))
    throw ScenarioError(s.source_file + ": key 'agents.initial[" + std::to_string(s.leader) + "]' = [" + fmt(p.x()) +
                        ", " + fmt(p.y()) + "]: the leader starts too far from the source for dt = " + fmt(s.dt) +
                        ": |grad J| = " + fmt(g) + " gives k_v*|grad J|*dt = " + fmt(move) +
                        " m and k_omega*|grad J|*dt = " + fmt(turn) +
                        " rad in the first step; each must be <= half of Box2D's per-step cap (1 m, pi/4 rad)");
}

}  // namespace

void resolve_initial_conditions(Scenario& s) {
  const auto field = make_field(s.field);
  const CertificateRoom room = certificate_room(s);
  if (s.random_init.enabled) draw_random_start(s, *field, room);
  // Checks that apply to listed and generated states alike.
  check_bodies(s);
  std::vector<Vec2> g(s.n);
  for (int i = 0; i < s.n; ++i) g[i] = field->gradient(s.initial[i].p);
  check_initial_graph(s, g);
  check_certificate_room(s, g, room);
  check_leader_first_step(s, *field);
}

}  // namespace flockbox
