#include "render/frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "render/plot.hpp"

namespace flockbox::render {

FrameStyle DefaultFrameStyle() { return FrameStyle{}; }

namespace {

void check_size(std::size_t got, std::size_t n, const char* what, bool allow_one = false) {
  if (got != 0 && got != n && !(allow_one && got == 1))
    throw std::invalid_argument(std::string("FrameData: ") + what + " has " + std::to_string(got) + " entries, positions has " +
                                std::to_string(n));
}

double radius_of(const FrameData& f, const FrameStyle& s, std::size_t i) {
  if (f.radii.empty()) return s.default_radius;
  return f.radii.size() == 1 ? f.radii[0] : f.radii[i];
}

void validate(const FrameData& f) {
  const std::size_t n = f.positions.size();
  check_size(f.radii.size(), n, "radii", true);
  check_size(f.headings.size(), n, "headings");
  check_size(f.roles.size(), n, "roles");
  check_size(f.initial_positions.size(), n, "initial_positions");
  check_size(f.trails.size(), n, "trails");
  check_size(f.gradient_arrows.size(), n, "gradient_arrows");
  for (const FrameEdge& e : f.edges) {
    if (e.i < 0 || e.j < 0 || static_cast<std::size_t>(e.i) >= n || static_cast<std::size_t>(e.j) >= n)
      throw std::invalid_argument("FrameData: edge (" + std::to_string(e.i) + ", " + std::to_string(e.j) + ") with " +
                                  std::to_string(n) + " agents");
  }
}

bool is_leader(const FrameData& f, std::size_t i) { return !f.roles.empty() && f.roles[i] == AgentRole::Leader; }

// Rough text width (DejaVu Sans averages a little under 0.6 em per character).
double text_w(const std::string& s, double size) {
  std::size_t n = 0;
  for (const char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;  // code points
  return 0.6 * size * static_cast<double>(n);
}

// Sizes derived from the style (px).
struct Metrics {
  double fs, lfs, row, sample, pad, header_h, sb_h;
  explicit Metrics(const FrameStyle& st)
      : fs(st.font_px), lfs(0.9 * st.font_px), row(1.45 * lfs), sample(2.2 * lfs), pad(0.5 * lfs),
        header_h(std::round(1.15 * st.font_px + 14.0)), sb_h(std::round(0.9 * st.font_px + 20.0)) {}
};

// Fading of edges and trails in a crowd (1 below style.crowd_n agents).
double crowd_fade(const FrameData& f, const FrameStyle& st) {
  const double n = static_cast<double>(f.positions.size());
  return st.crowd_n > 0 && n >= st.crowd_n ? std::sqrt(st.crowd_n / n) : 1.0;
}
bool crowded(const FrameData& f, const FrameStyle& st) { return st.crowd_n > 0 && static_cast<int>(f.positions.size()) >= st.crowd_n; }

// Source marker: a hollow target ring with four ticks, larger than the leader's disc so a leader sitting
// on the source stays visible inside it.
double source_ring_px(const FrameData& f, const FrameStyle& st, double px_per_m) {
  double r = st.default_radius;
  for (std::size_t i = 0; i < f.positions.size(); ++i)
    if (is_leader(f, i)) r = radius_of(f, st, i);
  return std::max(7.0, r * px_per_m + 4.0);
}

std::vector<LegendEntry> auto_legend(const FrameData& f, const FrameStyle& st) {
  std::vector<LegendEntry> out;
  const std::size_t n = f.positions.size();
  if (!f.obstacle_polygons.empty() || !f.obstacle_circles.empty()) out.push_back({"obstacle", st.obstacle, LegendSymbol::Disc});
  if (st.show_edges && !f.edges.empty()) {
    out.push_back({"edge", st.edge, LegendSymbol::Line, !crowded(f, st)});  // build_frame_scene updates `dashed` as drawn
    if (std::any_of(f.edges.begin(), f.edges.end(), [](const FrameEdge& e) { return e.active; }))
      out.push_back({"CBF active", st.active_edge, LegendSymbol::Line});
  }
  if (!f.initial_positions.empty()) out.push_back({"initial position", st.initial, LegendSymbol::Ring});
  bool any_leader = false;
  for (std::size_t i = 0; i < n; ++i) any_leader = any_leader || is_leader(f, i);
  if (any_leader) out.push_back({"leader", st.leader, LegendSymbol::Disc});
  if (n > (any_leader ? 1u : 0u)) out.push_back({"follower", st.follower, LegendSymbol::Disc});
  if (!f.headings.empty()) out.push_back({"heading", st.heading, LegendSymbol::Arrow});
  if (!f.gradient_arrows.empty()) out.push_back({"gradient difference", st.gradient, LegendSymbol::Arrow});
  if (f.source) out.push_back({"source", st.source, LegendSymbol::Ring});
  return out;
}

// Where the data lies in pixel space: 2 px cells, marked by what is drawn (with its antialiasing
// fringe), and a summed-area table so any box can be tested in O(1).
class Occupancy {
 public:
  Occupancy(int w, int h) : cw_(std::max(1, (w + kCell - 1) / kCell)), ch_(std::max(1, (h + kCell - 1) / kCell)),
                            cells_(static_cast<std::size_t>(cw_) * ch_, 0) {}
  void disc(const Vec2& c, double r) {
    if (!std::isfinite(c.x()) || !std::isfinite(c.y()) || !std::isfinite(r)) return;
    const int i0 = clampi(std::floor((c.x() - r) / kCell), cw_), i1 = clampi(std::floor((c.x() + r) / kCell), cw_);
    const int j0 = clampi(std::floor((c.y() - r) / kCell), ch_), j1 = clampi(std::floor((c.y() + r) / kCell), ch_);
    if (r <= kCell) {  // small marks (trails, thin lines): the bounding cells, no distance test
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) cells_[static_cast<std::size_t>(j) * cw_ + i] = 1;
      return;
    }
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double dx = std::max({kCell * i - c.x(), 0.0, c.x() - kCell * (i + 1)});
        const double dy = std::max({kCell * j - c.y(), 0.0, c.y() - kCell * (j + 1)});
        if (dx * dx + dy * dy <= r * r) cells_[static_cast<std::size_t>(j) * cw_ + i] = 1;
      }
  }
  void segment(const Vec2& a, const Vec2& b, double hw, bool skip_start = false) {
    const double len = (b - a).norm();
    if (!std::isfinite(len)) return;
    const int steps = std::min(100000, static_cast<int>(std::ceil(len / kCell)));
    for (int k = skip_start ? 1 : 0; k <= steps; ++k) disc(a + (b - a) * (steps ? static_cast<double>(k) / steps : 0.0), hw);
  }
  /// A polyline in pixels, decimated to about one mark per cell (a 500-step trail moves a few px).
  void polyline(const std::vector<Vec2>& px, double hw) {
    if (px.empty()) return;
    Vec2 last = px.front();
    disc(last, hw);
    for (std::size_t k = 1; k < px.size(); ++k) {
      if ((px[k] - last).squaredNorm() < kCell * kCell && k + 1 < px.size()) continue;
      segment(last, px[k], hw, true);
      last = px[k];
    }
  }
  void polygon(const std::vector<Vec2>& p) {
    if (p.size() < 3) return;
    double x0 = p[0].x(), x1 = x0, y0 = p[0].y(), y1 = y0;
    for (const Vec2& q : p) { x0 = std::min(x0, q.x()); x1 = std::max(x1, q.x()); y0 = std::min(y0, q.y()); y1 = std::max(y1, q.y()); }
    const int i0 = clampi(std::floor(x0 / kCell), cw_), i1 = clampi(std::floor(x1 / kCell), cw_);
    const int j0 = clampi(std::floor(y0 / kCell), ch_), j1 = clampi(std::floor(y1 / kCell), ch_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double x = kCell * (i + 0.5), y = kCell * (j + 0.5);
        bool in = false;  // crossing number
        for (std::size_t a = 0, b = p.size() - 1; a < p.size(); b = a++)
          if ((p[a].y() > y) != (p[b].y() > y) && x < (p[b].x() - p[a].x()) * (y - p[a].y()) / (p[b].y() - p[a].y()) + p[a].x()) in = !in;
        if (in) cells_[static_cast<std::size_t>(j) * cw_ + i] = 1;
      }
    for (std::size_t a = 0, b = p.size() - 1; a < p.size(); b = a++) segment(p[b], p[a], 2.0);
  }
  void finish() {
    sum_.assign(static_cast<std::size_t>(cw_ + 1) * (ch_ + 1), 0);
    for (int j = 0; j < ch_; ++j)
      for (int i = 0; i < cw_; ++i)
        sum_[idx(i + 1, j + 1)] = cells_[static_cast<std::size_t>(j) * cw_ + i] + sum_[idx(i, j + 1)] + sum_[idx(i + 1, j)] - sum_[idx(i, j)];
  }
  /// Marked cells overlapping the pixel rect.
  long count(const Rect& r) const {
    const int i0 = std::clamp(static_cast<int>(std::floor(r.min.x() / kCell)), 0, cw_), i1 = std::clamp(static_cast<int>(std::ceil(r.max.x() / kCell)), 0, cw_);
    const int j0 = std::clamp(static_cast<int>(std::floor(r.min.y() / kCell)), 0, ch_), j1 = std::clamp(static_cast<int>(std::ceil(r.max.y() / kCell)), 0, ch_);
    if (i1 <= i0 || j1 <= j0) return 0;
    return sum_[idx(i1, j1)] - sum_[idx(i0, j1)] - sum_[idx(i1, j0)] + sum_[idx(i0, j0)];
  }

 private:
  static constexpr int kCell = 2;
  int cw_, ch_;
  std::vector<std::uint8_t> cells_;
  std::vector<long> sum_;
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * (cw_ + 1) + i; }
  static int clampi(double v, int n) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(n - 1))); }
};

// Marks everything build_frame_scene draws in the world layers, inside `clip` (the data area).
void mark_data(Occupancy& occ, const FrameData& f, const FrameStyle& st, const View& v) {
  const double s = v.scale_x();
  const std::size_t n = f.positions.size();
  const double aa = 1.5;  // antialiasing fringe and rounding
  for (const auto& p : f.obstacle_polygons) {
    std::vector<Vec2> px;
    for (const Vec2& q : p) px.push_back(v.to_pixels(q));
    occ.polygon(px);
  }
  for (const auto& c : f.obstacle_circles) occ.disc(v.to_pixels(c.center), c.radius * s + aa);
  if (st.show_trails) {
    std::vector<Vec2> px;
    for (const auto& t : f.trails) {
      px.clear();
      for (const Vec2& q : t) px.push_back(v.to_pixels(q));
      occ.polyline(px, 0.5 * st.trail_px + aa);
    }
  }
  if (st.show_edges)
    for (const FrameEdge& e : f.edges)
      occ.segment(v.to_pixels(f.positions[static_cast<std::size_t>(e.i)]), v.to_pixels(f.positions[static_cast<std::size_t>(e.j)]),
                  0.5 * (e.active ? st.active_edge_px : st.edge_px) + aa);
  for (std::size_t i = 0; i < f.initial_positions.size(); ++i) occ.disc(v.to_pixels(f.initial_positions[i]), radius_of(f, st, i) * s + aa);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = v.to_pixels(f.positions[i]);
    const double r = radius_of(f, st, i);
    occ.disc(p, r * s + aa);
    if (!f.headings.empty()) occ.segment(p, v.to_pixels(f.positions[i] + (r + st.heading_px / s) * heading(f.headings[i])), 3.0 + aa);
    if (!f.gradient_arrows.empty())
      occ.segment(p, v.to_pixels(f.positions[i] + f.gradient_arrows[i] * st.gradient_scale), 3.0 + aa);
  }
  if (f.source) occ.disc(v.to_pixels(*f.source), source_ring_px(f, st, s) + 6.0 + aa);
}

Rect box_at(double x, double y, double w, double h) { return Rect{{x, y}, {x + w, y + h}}; }
bool overlaps(const Rect& a, const Rect& b) {
  return a.min.x() < b.max.x() && b.min.x() < a.max.x() && a.min.y() < b.max.y() && b.min.y() < a.max.y();
}
Rect grown(const Rect& r, double d) { return Rect{r.min - Vec2(d, d), r.max + Vec2(d, d)}; }

// First free spot for a (w x h) box inside `area`: the corners in `corners` order (0 TR, 1 TL, 2 BR,
// 3 BL), then along the borders, then anywhere (8 px steps). Free: no data cell within 3 px and no
// overlap with `avoid`.
std::optional<Rect> find_free(const Occupancy& occ, const Rect& area, double w, double h, const std::vector<int>& corners,
                              const std::vector<Rect>& avoid, const std::optional<Vec2>& hint) {
  const double inset = 6.0;
  const double x0 = std::round(area.min.x() + inset), x1 = std::round(area.max.x() - inset - w);
  const double y0 = std::round(area.min.y() + inset), y1 = std::round(area.max.y() - inset - h);
  if (x1 < x0 || y1 < y0) return std::nullopt;
  auto ok = [&](double x, double y) {
    const Rect r = box_at(x, y, w, h);
    if (occ.count(grown(r, 3.0)) != 0) return false;
    for (const Rect& a : avoid)
      if (overlaps(grown(r, 4.0), a)) return false;
    return true;
  };
  if (hint && hint->x() >= x0 && hint->x() <= x1 && hint->y() >= y0 && hint->y() <= y1 && ok(hint->x(), hint->y()))
    return box_at(hint->x(), hint->y(), w, h);
  for (const int c : corners) {
    const double x = (c == 0 || c == 2) ? x1 : x0, y = c < 2 ? y0 : y1;
    if (ok(x, y)) return box_at(x, y, w, h);
  }
  const double step = 8.0;
  const bool top_first = corners.empty() || corners[0] < 2;
  for (const double y : top_first ? std::vector<double>{y0, y1} : std::vector<double>{y1, y0})
    for (double x = x1; x >= x0; x -= step)
      if (ok(x, y)) return box_at(x, y, w, h);
  for (const double x : {x1, x0})
    for (double y = y0; y <= y1; y += step)
      if (ok(x, y)) return box_at(x, y, w, h);
  for (double y = y0; y <= y1; y += step)
    for (double x = x1; x >= x0; x -= step)
      if (ok(x, y)) return box_at(x, y, w, h);
  return std::nullopt;
}

double scale_bar_length_m(double data_w_px, double px_per_m) {
  const double target_m = 0.2 * data_w_px / px_per_m;
  const double mag = std::pow(10.0, std::floor(std::log10(target_m)));
  const double f1 = target_m / mag;
  return (f1 >= 5 ? 5.0 : f1 >= 2 ? 2.0 : 1.0) * mag;
}

struct LegendSize { double w = 0, h = 0; };
LegendSize legend_size(const std::vector<LegendEntry>& entries, const Metrics& m) {
  double tw = 0.0;
  for (const LegendEntry& e : entries) tw = std::max(tw, text_w(e.label, m.lfs));
  return {std::round(3 * m.pad + m.sample + tw + 4.0), std::round(2 * m.pad + m.row * static_cast<double>(entries.size()))};
}

}  // namespace

Rect frame_extent(const FrameData& f, const FrameStyle& s) {
  std::vector<Vec2> pts = f.positions;
  pts.insert(pts.end(), f.initial_positions.begin(), f.initial_positions.end());
  for (const auto& t : f.trails) pts.insert(pts.end(), t.begin(), t.end());
  for (const auto& p : f.obstacle_polygons) pts.insert(pts.end(), p.begin(), p.end());
  for (const auto& c : f.obstacle_circles) {
    pts.push_back(c.center - Vec2(c.radius, c.radius));
    pts.push_back(c.center + Vec2(c.radius, c.radius));
  }
  if (f.source) pts.push_back(*f.source);
  if (pts.empty() && f.field) return f.field->rect;
  double rmax = f.radii.empty() ? s.default_radius : *std::max_element(f.radii.begin(), f.radii.end());
  Rect r = bounding_rect(pts, rmax);
  const double pad = 0.025 * std::max(r.width(), r.height());
  r.min -= Vec2(pad, pad);
  r.max += Vec2(pad, pad);
  return r;
}

FrameLayout layout_frame(const FrameData& f, int width, int height, const FrameStyle& st) {
  validate(f);
  const Metrics m(st);
  FrameLayout L;
  const bool header = !f.title.empty() || !f.panel.empty() || (st.show_time && f.time);
  L.header = Rect{{0.0, 0.0}, {static_cast<double>(width), header ? m.header_h : 0.0}};
  const std::vector<LegendEntry> entries = !st.show_legend ? std::vector<LegendEntry>{} : f.legend.empty() ? auto_legend(f, st) : f.legend;
  const LegendSize ls = legend_size(entries, m);
  const Rect world = f.camera.value_or(frame_extent(f, st));
  double right = 0.0, bottom = 0.0;  // reserved strips
  for (int attempt = 0; attempt < 3; ++attempt) {
    L.data = Rect{{0.0, L.header.max.y()}, {std::max(1.0, width - right), std::max(L.header.max.y() + 1.0, height - bottom)}};
    L.view = fit_view(world, L.data, st.margin_px);
    L.legend.reset();
    L.scale_bar.reset();
    Occupancy occ(width, height);
    mark_data(occ, f, st, L.view);
    occ.finish();
    std::vector<Rect> avoid;
    if (!entries.empty()) {
      if (right > 0.0) {
        L.legend = box_at(std::round(width - right + 4.0), L.data.min.y() + 6.0, ls.w, ls.h);
      } else {
        L.legend = find_free(occ, L.data, ls.w, ls.h, {0, 1, 2, 3}, {}, f.legend_hint);
        if (!L.legend) { right = ls.w + 12.0; continue; }
      }
      avoid.push_back(*L.legend);
    }
    if (st.show_scale_bar) {
      L.scale_bar_m = scale_bar_length_m(L.data.width(), L.view.scale_x());
      const double len_px = std::round(L.scale_bar_m * L.view.scale_x());
      const double w = std::max(len_px, text_w(format_tick(L.scale_bar_m, L.scale_bar_m) + " m", 0.9 * m.fs)) + 12.0;
      if (bottom > 0.0) {
        L.scale_bar = box_at(6.0, std::round(height - bottom + 2.0), w, m.sb_h);
      } else {
        L.scale_bar = find_free(occ, L.data, w, m.sb_h, {3, 2, 1, 0}, avoid, f.scale_bar_hint);
        if (!L.scale_bar) { bottom = m.sb_h + 4.0; continue; }
      }
    }
    break;
  }
  L.legend_strip = right > 0.0;
  L.scale_bar_strip = bottom > 0.0;
  return L;
}

Scene build_frame_scene(const FrameData& f, int width, int height, const FrameStyle& st) {
  return build_frame_scene(f, layout_frame(f, width, height, st), width, height, st);
}

namespace {

Layer& add_world_layer(Scene& sc, const FrameLayout& L, const char* name) {
  Layer& l = sc.add_layer(name);
  l.clip = L.data;  // nothing of the world spills into the header or the reserved strips
  return l;
}

void add_field_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st) {
  const FieldGrid& g = *f.field;
  ScalarImage im;
  im.rect = g.rect;
  im.nx = g.nx;
  im.ny = g.ny;
  im.values = g.values;
  im.alpha = st.show_heatmap ? 255 : 0;
  if (st.show_contours && st.contour_count > 0) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (const float v : g.values)
      if (std::isfinite(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
    for (int k = 1; k <= st.contour_count && lo < hi; ++k) im.contour_levels.push_back(lo + (hi - lo) * k / (st.contour_count + 1.0));
    if (!st.show_heatmap) im.contour_line.color = {90, 90, 90, 200};
  }
  add_world_layer(sc, L, "field").items.push_back(std::move(im));
}

void add_obstacle_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st) {
  Layer& l = add_world_layer(sc, L, "obstacles");
  for (const auto& p : f.obstacle_polygons) l.items.push_back(Polygon{p, st.obstacle, LineStyle{st.obstacle_edge, 1.0f}});
  for (const auto& c : f.obstacle_circles) {
    l.items.push_back(Disc{c.center, c.radius, st.obstacle});
    l.items.push_back(Circle{c.center, c.radius, LineStyle{st.obstacle_edge, 1.0f}});
  }
}

void add_trail_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st, double fade) {
  Color trail = st.trail;
  trail.a = static_cast<std::uint8_t>(std::lround(trail.a * fade));
  Layer& l = add_world_layer(sc, L, "trails");
  // Followers first, the leader's trail on top.
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < f.positions.size(); ++i)
      if (f.trails[i].size() > 1 && is_leader(f, i) == (pass == 1))
        l.items.push_back(Polyline{f.trails[i], LineStyle{is_leader(f, i) ? st.leader_trail : trail, st.trail_px}});
}

// Ink density of the plain edges: how many edge widths cover the flock's bounding box on average.
double edge_ink_density(const FrameData& f, const FrameStyle& st, const View& view) {
  double ink = 0.0;
  Vec2 lo = view.to_pixels(f.positions[0]), hi = lo;
  for (const Vec2& p : f.positions) {
    lo = lo.cwiseMin(view.to_pixels(p));
    hi = hi.cwiseMax(view.to_pixels(p));
  }
  for (const FrameEdge& e : f.edges)
    if (!e.active) ink += (f.positions[static_cast<std::size_t>(e.i)] - f.positions[static_cast<std::size_t>(e.j)]).norm() * view.scale_x() * st.edge_px;
  return ink / std::max(1.0, (hi - lo).prod());
}

// Returns whether the plain edges were drawn solid (crowded) rather than dashed.
bool add_edge_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st, double fade) {
  Layer& l = add_world_layer(sc, L, "edges");
  // Dense graphs (a complete graph of 60 agents has 1770 edges) get an alpha that keeps the bundle
  // a translucent haze (about 35 % cover) instead of a solid blot.
  const double density = edge_ink_density(f, st, L.view);
  const bool crowd = crowded(f, st) || density > 1.0;
  double edge_alpha = st.edge.a * fade;
  if (density > 1.0) edge_alpha = std::min(edge_alpha, 255.0 * (1.0 - std::pow(0.65, 1.0 / density)));
  Color edge_color = st.edge;
  edge_color.a = static_cast<std::uint8_t>(std::clamp(std::lround(edge_alpha), 4L, 255L));
  for (int pass = 0; pass < 2; ++pass)  // active (highlighted) edges above the others
    for (const FrameEdge& e : f.edges) {
      if (e.active != (pass == 1)) continue;
      const Vec2 &a = f.positions[static_cast<std::size_t>(e.i)], &b = f.positions[static_cast<std::size_t>(e.j)];
      if (e.active)
        l.items.push_back(Segment{a, b, LineStyle{st.active_edge, st.active_edge_px}});
      else if (crowd)
        l.items.push_back(Segment{a, b, LineStyle{edge_color, static_cast<float>(st.edge_px * fade)}});
      else
        l.items.push_back(Segment{a, b, LineStyle{st.edge, st.edge_px, true, 5.0f, 4.0f}});
    }
  return crowd;
}

void add_agent_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st) {
  const double px_per_m = L.view.scale_x();
  Layer& agents = add_world_layer(sc, L, "agents");
  for (std::size_t i = 0; i < f.initial_positions.size(); ++i)
    agents.items.push_back(Circle{f.initial_positions[i], radius_of(f, st, i), LineStyle{st.initial, 1.0f}});
  for (int pass = 0; pass < 2; ++pass)  // the leader above the followers
    for (std::size_t i = 0; i < f.positions.size(); ++i)
      if (is_leader(f, i) == (pass == 1)) agents.items.push_back(Disc{f.positions[i], radius_of(f, st, i), pass ? st.leader : st.follower});
  for (std::size_t i = 0; i < f.headings.size(); ++i) {
    const double len = radius_of(f, st, i) + st.heading_px / px_per_m;
    agents.items.push_back(Arrow{f.positions[i], f.positions[i] + len * heading(f.headings[i]), LineStyle{st.heading, 1.5f}, 6.0f});
  }
  for (std::size_t i = 0; i < f.gradient_arrows.size(); ++i) {
    const Vec2 d = f.gradient_arrows[i] * st.gradient_scale;
    if (d.norm() * px_per_m >= 1.0) agents.items.push_back(Arrow{f.positions[i], f.positions[i] + d, LineStyle{st.gradient, 1.5f}, 6.0f});
  }
  if (f.source) {
    // Hollow, above the agents: a leader on the source shows through the ring.
    const double R = source_ring_px(f, st, px_per_m) / px_per_m, tick = 5.0 / px_per_m, gap = 1.0 / px_per_m;
    agents.items.push_back(Circle{*f.source, R, LineStyle{st.source, 2.0f}});
    for (const Vec2& d : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)})
      agents.items.push_back(Segment{*f.source + d * (R + gap), *f.source + d * (R + gap + tick), LineStyle{st.source, 2.0f}});
  }
}

// Panel tag, time, title (left to right; the title is centred when it fits).
void add_header_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st, const Metrics& m, int width) {
  Layer& hd = sc.add_layer("header", Space::Screen);
  double hx = 8.0;
  const double hy = 0.5 * L.header.height();
  if (!f.panel.empty()) {
    hd.items.push_back(Text{{hx, hy}, f.panel, static_cast<float>(1.15 * m.fs), st.text, HAlign::Left, VAlign::Middle});
    hx += text_w(f.panel, 1.15 * m.fs) + 10.0;
  }
  if (st.show_time && f.time) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %.2f s", *f.time);
    hd.items.push_back(Text{{hx, hy}, buf, static_cast<float>(m.fs), st.text, HAlign::Left, VAlign::Middle});
    hx += text_w(buf, m.fs) + 16.0;
  }
  if (!f.title.empty()) {
    const double tw = text_w(f.title, 1.15 * m.fs);
    if (0.5 * (width - tw) >= hx)
      hd.items.push_back(Text{{0.5 * width, hy}, f.title, static_cast<float>(1.15 * m.fs), st.text, HAlign::Center, VAlign::Middle});
    else
      hd.items.push_back(Text{{hx, hy}, f.title, static_cast<float>(1.15 * m.fs), st.text, HAlign::Left, VAlign::Middle});
  }
}

void add_scale_bar_layer(Scene& sc, const FrameLayout& L, const FrameStyle& st, const Metrics& m) {
  Layer& sb = sc.add_layer("scale_bar", Space::Screen);
  const double len_px = std::round(L.scale_bar_m * L.view.scale_x());
  const double x0 = std::round(L.scale_bar->min.x() + 6.0) + 0.5, y0 = std::round(L.scale_bar->max.y() - 8.0) + 0.5;
  const LineStyle bar{st.text, 2.0f};
  // White halo so the bar reads on the heat map.
  const Rect& b = *L.scale_bar;
  sb.items.push_back(Polygon{{b.min, {b.max.x(), b.min.y()}, b.max, {b.min.x(), b.max.y()}}, {255, 255, 255, 200}});
  sb.items.push_back(Segment{{x0, y0}, {x0 + len_px, y0}, bar});
  sb.items.push_back(Segment{{x0, y0 - 4}, {x0, y0 + 4}, LineStyle{st.text, 1.0f}});
  sb.items.push_back(Segment{{x0 + len_px, y0 - 4}, {x0 + len_px, y0 + 4}, LineStyle{st.text, 1.0f}});
  sb.items.push_back(Text{{x0 + 0.5 * len_px, y0 - 5}, format_tick(L.scale_bar_m, L.scale_bar_m) + " m", static_cast<float>(0.9 * m.fs),
                          st.text, HAlign::Center, VAlign::Bottom});
}

void add_legend_layer(Scene& sc, const FrameLayout& L, const FrameData& f, const FrameStyle& st, const Metrics& m, bool solid_edges) {
  std::vector<LegendEntry> legend = f.legend.empty() ? auto_legend(f, st) : f.legend;
  if (f.legend.empty())
    for (LegendEntry& e : legend)
      if (e.label == "edge") e.dashed = !solid_edges;  // as drawn
  Layer& lg = sc.add_layer("legend", Space::Screen);
  const Rect& b = *L.legend;
  const Vec2 b0 = b.min + Vec2(0.5, 0.5), b1 = b.max + Vec2(0.5, 0.5);
  lg.items.push_back(Polygon{{b0, {b1.x(), b0.y()}, b1, {b0.x(), b1.y()}}, {255, 255, 255, 235}, LineStyle{{160, 160, 160, 255}, 1.0f}});
  const double lfs = m.lfs, sample = m.sample, pad = m.pad;
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const LegendEntry& e = legend[i];
    const double y = b0.y() + pad + m.row * (static_cast<double>(i) + 0.5), x = b0.x() + pad;
    const Vec2 mid(x + 0.5 * sample, y);
    switch (e.symbol) {
      case LegendSymbol::Disc: lg.items.push_back(Disc{mid, 0.3 * lfs, e.color}); break;
      case LegendSymbol::Ring: lg.items.push_back(Circle{mid, 0.3 * lfs, LineStyle{e.color, e.color == st.source ? 2.0f : 1.0f}}); break;
      case LegendSymbol::Arrow: lg.items.push_back(Arrow{{x, y}, {x + sample, y}, LineStyle{e.color, 1.5f}, 6.0f}); break;
      case LegendSymbol::Line: lg.items.push_back(Segment{{x, y}, {x + sample, y}, LineStyle{e.color, 2.0f, e.dashed, 5.0f, 3.0f}}); break;
    }
    lg.items.push_back(Text{{x + sample + pad, y}, e.label, static_cast<float>(lfs), st.text, HAlign::Left, VAlign::Middle});
  }
}

}  // namespace

Scene build_frame_scene(const FrameData& f, const FrameLayout& L, int width, int height, const FrameStyle& st) {
  validate(f);
  const Metrics m(st);
  Scene sc;
  sc.width = width;
  sc.height = height;
  sc.clear = st.background;
  sc.view = L.view;
  if (f.field && (st.show_heatmap || st.show_contours)) add_field_layer(sc, L, f, st);
  if (!f.obstacle_polygons.empty() || !f.obstacle_circles.empty()) add_obstacle_layer(sc, L, f, st);
  const double fade = crowd_fade(f, st);
  if (st.show_trails && !f.trails.empty()) add_trail_layer(sc, L, f, st, fade);
  const bool solid_edges = st.show_edges && !f.edges.empty() ? add_edge_layer(sc, L, f, st, fade) : crowded(f, st);
  add_agent_layer(sc, L, f, st);
  add_header_layer(sc, L, f, st, m, width);
  if (L.scale_bar) add_scale_bar_layer(sc, L, st, m);
  if (L.legend) add_legend_layer(sc, L, f, st, m, solid_edges);
  return sc;
}

}  // namespace flockbox::render
