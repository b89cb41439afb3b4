#include "graph/proximity_graph.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <climits>
#include <limits>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace flockbox {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point = Kernel::Point_2;
using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 2, const Vec2*,
                                                         CGAL::Box_intersection_d::ID_FROM_HANDLE>;
// Below this many boxes the segment tree scans all pairs; 200 was fastest in bench_graph.
constexpr std::ptrdiff_t kBoxCutoff = 200;

void validate(std::span<const Vec2> points, double r, const char* who) {
  if (std::isnan(r) || r < 0.0) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": radius r must be >= 0, got " << r;
    throw std::invalid_argument(os.str());
  }
  if (points.size() > static_cast<std::size_t>(INT_MAX))
    throw std::invalid_argument(std::string(who) + ": too many points (" + std::to_string(points.size()) + ")");
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite()) {
      std::ostringstream os;
      os.precision(17);
      os << who << ": point " << k << " is not finite: (" << points[k].x() << ", " << points[k].y() << ")";
      throw std::invalid_argument(os.str());
    }
  }
}

}  // namespace

struct ProximityGraphBuilder::Impl {
  void build_boxes(std::span<const Vec2> points, double r, std::vector<Edge>& out);
  // False (nothing written) when the grid would need too many cells: the caller uses the boxes then.
  bool build_grid(std::span<const Vec2> points, double r, std::vector<Edge>& out);
  void build_delaunay(std::span<const Vec2> points, double r, std::vector<Edge>& out);
  // Shared: turn unordered pairs (i < j) into a sorted edge list via per-i buckets.
  void emit_sorted(int n, std::vector<Edge>& out);

  std::vector<Box> boxes_a, boxes_b;             // (n) each; box_intersection_d reorders both
  std::vector<Edge> pairs;                       // unordered edges
  std::vector<int> row_offsets, row_fill, row_cols;

  std::vector<int> cell_of, cell_offsets, cell_fill, cell_points;  // grid CSR: cell → its points, ascending
  std::vector<Vec2> cell_pos;                                      // (n) the points in cell order (locality)

  Delaunay dt;
  std::vector<int> order;                        // (n) point indices sorted by (x, y)
  std::vector<int> site_of;                      // (n) point → unique site
  std::vector<int> member_offsets, members;      // CSR (m+1), (n): site → its points, ascending
  std::vector<Vec2> site_pos;                    // (m)
  std::vector<std::pair<Point, int>> cgal_in;    // (m)
  std::vector<int> dt_offsets, dt_nbrs, dt_fill; // CSR of the Delaunay graph over sites
  std::vector<std::pair<int, int>> dt_edges;
  std::vector<int> stamp, queue;                 // BFS scratch
  std::vector<int> nb_offsets, nb_sites;         // CSR: site → sites strictly within r
  std::vector<int> scratch;                      // per-point candidate list
};

ProximityGraphBuilder::ProximityGraphBuilder(ProximityMethod method)
    : method_(method), impl_(std::make_unique<Impl>()) {}
ProximityGraphBuilder::~ProximityGraphBuilder() = default;
ProximityGraphBuilder::ProximityGraphBuilder(ProximityGraphBuilder&&) noexcept = default;
ProximityGraphBuilder& ProximityGraphBuilder::operator=(ProximityGraphBuilder&&) noexcept = default;

void ProximityGraphBuilder::build(std::span<const Vec2> points, double r, std::vector<Edge>& out) {
  validate(points, r, "ProximityGraphBuilder::build");
  out.clear();
  const int n = static_cast<int>(points.size());
  if (n < 2 || !(r > 0.0)) return;
  if (std::isinf(r)) {  // boxes would be unbounded; every finite pair qualifies anyway
    brute_force_edges(points, r, out);
    return;
  }
  switch (method_) {
    case ProximityMethod::UniformGrid:
      if (!impl_->build_grid(points, r, out)) impl_->build_boxes(points, r, out);
      break;
    case ProximityMethod::BoxIntersection: impl_->build_boxes(points, r, out); break;
    case ProximityMethod::Delaunay: impl_->build_delaunay(points, r, out); break;
  }
}

bool ProximityGraphBuilder::Impl::build_grid(std::span<const Vec2> points, double r, std::vector<Edge>& out) {
  const int n = static_cast<int>(points.size());
  double x0 = points[0].x(), y0 = points[0].y(), x1 = x0, y1 = y0;
  for (const Vec2& p : points) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  // Cells a little wider than r so that rounding in (x − x0)/c can never put a pair with |Δx| < r two
  // cells apart: with at most 1e7 cells across, the index is off by a few ulps of 1e7 (≈ 1e-8) ≪ 1e-6.
  const double c = r * (1.0 + 1e-6);
  const double fx = (x1 - x0) / c, fy = (y1 - y0) / c;
  const double max_cells = std::min(std::max(4.0 * n, 4096.0), 1e7);
  if (!(fx < max_cells && fy < max_cells && (std::floor(fx) + 1.0) * (std::floor(fy) + 1.0) <= max_cells)) return false;
  const int nx = static_cast<int>(fx) + 1, ny = static_cast<int>(fy) + 1;
  const int cells = nx * ny;
  cell_of.resize(static_cast<std::size_t>(n));
  cell_offsets.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>((points[i].x() - x0) / c));
    const int cy = std::min(ny - 1, static_cast<int>((points[i].y() - y0) / c));
    cell_of[i] = cy * nx + cx;
    ++cell_offsets[cell_of[i] + 1];
  }
  std::partial_sum(cell_offsets.begin(), cell_offsets.end(), cell_offsets.begin());
  cell_points.resize(static_cast<std::size_t>(n));
  cell_fill.assign(cell_offsets.begin(), cell_offsets.end() - 1);
  cell_pos.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int at = cell_fill[cell_of[i]]++;
    cell_points[at] = i;
    cell_pos[at] = points[i];
  }
  pairs.clear();
  auto test = [&](int p, int q) {  // positions in cell order
    if (!within_radius(cell_pos[p], cell_pos[q], r)) return;
    const int a = cell_points[p], b = cell_points[q];
    pairs.push_back(a < b ? Edge{a, b} : Edge{b, a});
  };
  // Each unordered pair once: inside a cell, then against the forward half of the 8 neighbours.
  constexpr int kForward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ny; ++cy) {
    for (int cx = 0; cx < nx; ++cx) {
      const int cell = cy * nx + cx;
      const int b0 = cell_offsets[cell], b1 = cell_offsets[cell + 1];
      if (b0 == b1) continue;
      for (int p = b0; p < b1; ++p)
        for (int q = p + 1; q < b1; ++q) test(p, q);
      for (const auto& d : kForward) {
        const int ox = cx + d[0], oy = cy + d[1];
        if (ox < 0 || ox >= nx || oy >= ny) continue;
        const int other = oy * nx + ox;
        const int o0 = cell_offsets[other], o1 = cell_offsets[other + 1];
        for (int p = b0; p < b1; ++p)
          for (int q = o0; q < o1; ++q) test(p, q);
      }
    }
  }
  emit_sorted(n, out);
  return true;
}

void ProximityGraphBuilder::Impl::build_boxes(std::span<const Vec2> points, double r, std::vector<Edge>& out) {
  const int n = static_cast<int>(points.size());
  // ‖a−b‖ < r implies |Δx|, |Δy| < r, so closed squares of half-width r/2 meet. Pad the half-width
  // and each bound so rounding in x ± h can never lose a pair; the exact test filters afterwards.
  const double h = 0.5 * r * (1.0 + 1e-9);
  constexpr double kPad = 4.0 * std::numeric_limits<double>::epsilon();
  boxes_a.clear();
  for (int i = 0; i < n; ++i) {
    const Vec2& p = points[i];
    const double px = h + kPad * (std::abs(p.x()) + h), py = h + kPad * (std::abs(p.y()) + h);
    double lo[2] = {p.x() - px, p.y() - py};
    double hi[2] = {p.x() + px, p.y() + py};
    boxes_a.emplace_back(lo, hi, &p);
  }
  boxes_b = boxes_a;  // the self-intersection needs two independently sortable copies
  pairs.clear();
  const Vec2* base = points.data();
  CGAL::box_intersection_d(
      boxes_a.begin(), boxes_a.end(), boxes_b.begin(), boxes_b.end(),
      [&](const Box& a, const Box& b) {
        if (!within_radius(*a.handle(), *b.handle(), r)) return;
        const int ia = static_cast<int>(a.handle() - base), ib = static_cast<int>(b.handle() - base);
        pairs.push_back(ia < ib ? Edge{ia, ib} : Edge{ib, ia});
      },
      CGAL::Box_intersection_d::Box_traits_d<Box>(), kBoxCutoff, CGAL::Box_intersection_d::CLOSED,
      CGAL::Box_intersection_d::COMPLETE);
  emit_sorted(n, out);
}

void ProximityGraphBuilder::Impl::emit_sorted(int n, std::vector<Edge>& out) {
  row_offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const Edge& e : pairs) ++row_offsets[e.i + 1];
  std::partial_sum(row_offsets.begin(), row_offsets.end(), row_offsets.begin());
  row_cols.resize(pairs.size());
  row_fill.assign(row_offsets.begin(), row_offsets.end() - 1);
  for (const Edge& e : pairs) row_cols[row_fill[e.i]++] = e.j;
  out.reserve(pairs.size());
  for (int i = 0; i < n; ++i) {
    const auto b = row_cols.begin() + row_offsets[i], en = row_cols.begin() + row_offsets[i + 1];
    std::sort(b, en);
    for (auto it = b; it != en; ++it) out.push_back({i, *it});
  }
}

void ProximityGraphBuilder::Impl::build_delaunay(std::span<const Vec2> points, double r, std::vector<Edge>& out) {
  const int n = static_cast<int>(points.size());
  Impl& s = *this;

  // 1. Merge coincident points into sites (Delaunay keeps one vertex per location).
  s.order.resize(n);
  std::iota(s.order.begin(), s.order.end(), 0);
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
    const Vec2 &pa = points[a], &pb = points[b];
    if (pa.x() != pb.x()) return pa.x() < pb.x();
    if (pa.y() != pb.y()) return pa.y() < pb.y();
    return a < b;
  });
  s.site_of.resize(n);
  s.member_offsets.clear();
  s.members.resize(n);
  s.site_pos.clear();
  for (int k = 0; k < n; ++k) {
    const int idx = s.order[k];
    if (k == 0 || points[idx] != points[s.order[k - 1]]) {
      s.member_offsets.push_back(k);
      s.site_pos.push_back(points[idx]);
    }
    s.site_of[idx] = static_cast<int>(s.site_pos.size()) - 1;
    s.members[k] = idx;  // ascending within a site thanks to the tie-break
  }
  const int m = static_cast<int>(s.site_pos.size());
  s.member_offsets.push_back(n);

  // 2. Delaunay graph over sites, as CSR.
  s.dt_offsets.assign(m + 1, 0);
  s.dt_edges.clear();
  if (m >= 2) {
    s.cgal_in.clear();
    for (int t = 0; t < m; ++t) s.cgal_in.emplace_back(Point(s.site_pos[t].x(), s.site_pos[t].y()), t);
    s.dt.clear();
    s.dt.insert(s.cgal_in.begin(), s.cgal_in.end());  // spatially sorted insertion
    for (auto e = s.dt.finite_edges_begin(); e != s.dt.finite_edges_end(); ++e) {
      const auto f = e->first;
      const int a = f->vertex(Delaunay::cw(e->second))->info();
      const int b = f->vertex(Delaunay::ccw(e->second))->info();
      s.dt_edges.emplace_back(a, b);
      ++s.dt_offsets[a + 1];
      ++s.dt_offsets[b + 1];
    }
  }
  std::partial_sum(s.dt_offsets.begin(), s.dt_offsets.end(), s.dt_offsets.begin());
  s.dt_nbrs.resize(s.dt_offsets[m]);
  s.dt_fill.assign(s.dt_offsets.begin(), s.dt_offsets.end() - 1);
  for (const auto& [a, b] : s.dt_edges) {
    s.dt_nbrs[s.dt_fill[a]++] = b;
    s.dt_nbrs[s.dt_fill[b]++] = a;
  }

  // 3. BFS from each site over Delaunay neighbours inside the disk. Exploration uses a radius
  // slightly above r so rounding in the squared distances can never cut the path that the exact
  // argument guarantees; edges themselves use the exact shared test within_radius.
  const double r_explore = r * (1.0 + 1e-9);
  s.stamp.assign(m, -1);
  s.nb_offsets.assign(1, 0);
  s.nb_sites.clear();
  for (int c = 0; c < m; ++c) {
    const Vec2 pc = s.site_pos[c];
    s.queue.clear();
    s.queue.push_back(c);
    s.stamp[c] = c;
    for (std::size_t head = 0; head < s.queue.size(); ++head) {
      const int u = s.queue[head];
      for (int k = s.dt_offsets[u]; k < s.dt_offsets[u + 1]; ++k) {
        const int v = s.dt_nbrs[k];
        if (s.stamp[v] == c) continue;
        s.stamp[v] = c;
        if (within_radius(s.site_pos[v], pc, r_explore)) {
          s.queue.push_back(v);
          if (within_radius(s.site_pos[v], pc, r)) s.nb_sites.push_back(v);
        }
      }
    }
    s.nb_offsets.push_back(static_cast<int>(s.nb_sites.size()));
  }

  // 4. Expand sites back to points, emitting each point's larger neighbours in ascending order.
  for (int i = 0; i < n; ++i) {
    const int si = s.site_of[i];
    s.scratch.clear();
    for (int k = s.member_offsets[si]; k < s.member_offsets[si + 1]; ++k)
      if (s.members[k] > i) s.scratch.push_back(s.members[k]);
    for (int q = s.nb_offsets[si]; q < s.nb_offsets[si + 1]; ++q) {
      const int t = s.nb_sites[q];
      for (int k = s.member_offsets[t]; k < s.member_offsets[t + 1]; ++k)
        if (s.members[k] > i) s.scratch.push_back(s.members[k]);
    }
    std::sort(s.scratch.begin(), s.scratch.end());
    for (int j : s.scratch) out.push_back({i, j});
  }
}

void brute_force_edges(std::span<const Vec2> points, double r, std::vector<Edge>& out) {
  validate(points, r, "brute_force_edges");
  out.clear();
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (within_radius(points[i], points[j], r)) out.push_back({i, j});
}

void complete_graph_edges(int n, std::vector<Edge>& out) {
  if (n < 0) throw std::invalid_argument("complete_graph_edges: n must be >= 0, got " + std::to_string(n));
  out.clear();
  out.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n > 0 ? n - 1 : 0) / 2);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) out.push_back({i, j});
}

}  // namespace flockbox
