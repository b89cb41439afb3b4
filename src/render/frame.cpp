#include "render/frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  const double pad = 0.05 * std::max(r.width(), r.height());
  r.min -= Vec2(pad, pad);
  r.max += Vec2(pad, pad);
  return r;
}

Scene build_frame_scene(const FrameData& f, int width, int height, const FrameStyle& st) {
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
  auto leader = [&](std::size_t i) { return !f.roles.empty() && f.roles[i] == AgentRole::Leader; };

  Scene sc;
  sc.width = width;
  sc.height = height;
  sc.clear = st.background;
  // Legend column on the right (width from the longest label), so it never hides the flock.
  const double lfs = st.font_px * 0.9;
  double legend_w = 0.0;
  if (st.show_legend) {
    std::size_t chars = f.legend.empty() ? 19 : 0;  // longest automatic label: "gradient difference"
    for (const LegendEntry& e : f.legend) chars = std::max(chars, e.label.size());
    legend_w = std::round(3.5 * lfs + 0.6 * lfs * static_cast<double>(chars)) + 16.0;
  }
  sc.view = fit_view(f.camera.value_or(frame_extent(f, st)),
                     Rect{{0.0, 0.0}, {std::max(1.0, width - legend_w), static_cast<double>(height)}}, st.margin_px);
  const double px_per_m = sc.view.scale_x();
  std::vector<LegendEntry> auto_legend;

  if (f.field && (st.show_heatmap || st.show_contours)) {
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
    Layer& l = sc.add_layer("field");
    l.items.push_back(std::move(im));
  }

  if (!f.obstacle_polygons.empty() || !f.obstacle_circles.empty()) {
    Layer& l = sc.add_layer("obstacles");
    for (const auto& p : f.obstacle_polygons) l.items.push_back(Polygon{p, st.obstacle, LineStyle{st.obstacle_edge, 1.0f}});
    for (const auto& c : f.obstacle_circles) {
      l.items.push_back(Disc{c.center, c.radius, st.obstacle});
      l.items.push_back(Circle{c.center, c.radius, LineStyle{st.obstacle_edge, 1.0f}});
    }
    auto_legend.push_back({"obstacle", st.obstacle, LegendSymbol::Disc});
  }

  if (st.show_trails && !f.trails.empty()) {
    Layer& l = sc.add_layer("trails");
    for (std::size_t i = 0; i < n; ++i)
      if (f.trails[i].size() > 1) l.items.push_back(Polyline{f.trails[i], LineStyle{leader(i) ? st.leader_trail : st.trail, st.trail_px}});
  }

  if (st.show_edges && !f.edges.empty()) {
    Layer& l = sc.add_layer("edges");
    bool any_active = false;
    for (const FrameEdge& e : f.edges) {
      const Vec2 &a = f.positions[static_cast<std::size_t>(e.i)], &b = f.positions[static_cast<std::size_t>(e.j)];
      if (e.active) {
        any_active = true;
        l.items.push_back(Segment{a, b, LineStyle{st.active_edge, st.active_edge_px}});
      } else {
        l.items.push_back(Segment{a, b, LineStyle{st.edge, st.edge_px, true, 5.0f, 4.0f}});
      }
    }
    auto_legend.push_back({"edge", st.edge, LegendSymbol::Line, true});
    if (any_active) auto_legend.push_back({"CBF active", st.active_edge, LegendSymbol::Line});
  }

  Layer& agents = sc.add_layer("agents");
  if (!f.initial_positions.empty()) {
    for (std::size_t i = 0; i < n; ++i)
      agents.items.push_back(Circle{f.initial_positions[i], radius_of(f, st, i), LineStyle{st.initial, 1.0f}});
    auto_legend.push_back({"initial position", st.initial, LegendSymbol::Ring});
  }
  bool any_leader = false;
  for (std::size_t i = 0; i < n; ++i) {
    any_leader = any_leader || leader(i);
    agents.items.push_back(Disc{f.positions[i], radius_of(f, st, i), leader(i) ? st.leader : st.follower});
  }
  if (any_leader) auto_legend.push_back({"leader", st.leader, LegendSymbol::Disc});
  if (n > (any_leader ? 1u : 0u)) auto_legend.push_back({"follower", st.follower, LegendSymbol::Disc});
  if (!f.headings.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const double len = radius_of(f, st, i) + st.heading_px / px_per_m;
      agents.items.push_back(Arrow{f.positions[i], f.positions[i] + len * heading(f.headings[i]), LineStyle{st.heading, 1.5f}, 6.0f});
    }
    auto_legend.push_back({"heading", st.heading, LegendSymbol::Arrow});
  }
  if (!f.gradient_arrows.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 d = f.gradient_arrows[i] * st.gradient_scale;
      if (d.norm() * px_per_m >= 1.0)
        agents.items.push_back(Arrow{f.positions[i], f.positions[i] + d, LineStyle{st.gradient, 1.5f}, 6.0f});
    }
    auto_legend.push_back({"gradient difference", st.gradient, LegendSymbol::Arrow});
  }
  if (f.source) {
    agents.items.push_back(Disc{*f.source, 5.0 / px_per_m, st.source});
    auto_legend.push_back({"source", st.source, LegendSymbol::Disc});
  }

  // Overlays.
  Layer& ov = sc.add_layer("overlay", Space::Screen);
  const float fs = st.font_px;
  double ty = 8.0;
  if (!f.title.empty()) {
    ov.items.push_back(Text{{0.5 * (width - legend_w), ty}, f.title, fs * 1.15f, st.text, HAlign::Center, VAlign::Top});
  }
  if (st.show_time && f.time) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %.2f s", *f.time);
    ov.items.push_back(Text{{10.0, ty}, buf, fs, st.text, HAlign::Left, VAlign::Top});
  }
  if (st.show_scale_bar) {
    const double target_m = 0.2 * width / px_per_m;
    const double mag = std::pow(10.0, std::floor(std::log10(target_m)));
    const double f1 = target_m / mag;
    const double len_m = (f1 >= 5 ? 5.0 : f1 >= 2 ? 2.0 : 1.0) * mag;
    const double len_px = std::round(len_m * px_per_m);
    const double x0 = 12.5, y0 = height - 14.5;
    const LineStyle bar{st.text, 2.0f};
    // White halo so the bar reads on the heat map.
    ov.items.push_back(Polygon{{{x0 - 4, y0 - fs - 8}, {x0 + len_px + 4, y0 - fs - 8}, {x0 + len_px + 4, y0 + 6}, {x0 - 4, y0 + 6}},
                               {255, 255, 255, 190}});
    ov.items.push_back(Segment{{x0, y0}, {x0 + len_px, y0}, bar});
    ov.items.push_back(Segment{{x0, y0 - 4}, {x0, y0 + 4}, LineStyle{st.text, 1.0f}});
    ov.items.push_back(Segment{{x0 + len_px, y0 - 4}, {x0 + len_px, y0 + 4}, LineStyle{st.text, 1.0f}});
    ov.items.push_back(Text{{x0 + 0.5 * len_px, y0 - 4}, format_tick(len_m, len_m) + " m", fs * 0.9f, st.text, HAlign::Center, VAlign::Bottom});
  }
  const std::vector<LegendEntry>& legend = f.legend.empty() ? auto_legend : f.legend;
  if (st.show_legend && !legend.empty()) {
    const double row = 1.45 * lfs, sample = 2.2 * lfs, pad = 0.5 * lfs;
    const double bw = legend_w - 16.0, bh = 2 * pad + row * static_cast<double>(legend.size());
    const Vec2 b0(std::round(width - 8.0 - bw) + 0.5, 8.5);
    ov.items.push_back(Polygon{{b0, {b0.x() + bw, b0.y()}, {b0.x() + bw, b0.y() + bh}, {b0.x(), b0.y() + bh}},
                               {255, 255, 255, 215}, LineStyle{{160, 160, 160, 255}, 1.0f}});
    for (std::size_t i = 0; i < legend.size(); ++i) {
      const LegendEntry& e = legend[i];
      const double y = b0.y() + pad + row * (static_cast<double>(i) + 0.5), x = b0.x() + pad;
      const Vec2 mid(x + 0.5 * sample, y);
      switch (e.symbol) {
        case LegendSymbol::Disc: ov.items.push_back(Disc{mid, 0.3 * lfs, e.color}); break;
        case LegendSymbol::Ring: ov.items.push_back(Circle{mid, 0.3 * lfs, LineStyle{e.color, 1.0f}}); break;
        case LegendSymbol::Arrow: ov.items.push_back(Arrow{{x, y}, {x + sample, y}, LineStyle{e.color, 1.5f}, 6.0f}); break;
        case LegendSymbol::Line: ov.items.push_back(Segment{{x, y}, {x + sample, y}, LineStyle{e.color, 2.0f, e.dashed, 5.0f, 3.0f}}); break;
      }
      ov.items.push_back(Text{{x + sample + pad, y}, e.label, static_cast<float>(lfs), st.text, HAlign::Left, VAlign::Middle});
    }
  }
  return sc;
}

}  // namespace flockbox::render
