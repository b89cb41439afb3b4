#include "render/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace flockbox::render {

PlotStyle DefaultPlotStyle() { return PlotStyle{}; }

namespace {
// step = nf * 10^e with nf in {1, 2, 5, 10}.
void nice_parts(double lo, double hi, int target, double* nf, int* e) {
  const double range = std::abs(hi - lo);
  if (!(range > 0.0) || !std::isfinite(range)) { *nf = 1.0; *e = 0; return; }
  const double raw = range / std::max(1, target);
  *e = static_cast<int>(std::floor(std::log10(raw)));
  const double f = raw / std::pow(10.0, *e);
  *nf = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
}
// k * nf * 10^e, dividing by an exact power of ten for e < 0 (0.6, not 0.6000000000000001).
double tick_value(double k, double nf, int e) {
  return e >= 0 ? k * nf * std::pow(10.0, e) : (k * nf) / std::pow(10.0, -e);
}
}  // namespace

double nice_step(double lo, double hi, int target) {
  double nf = 1.0;
  int e = 0;
  nice_parts(lo, hi, target, &nf, &e);
  return tick_value(1.0, nf, e);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (lo > hi) std::swap(lo, hi);
  double nf = 1.0;
  int e = 0;
  nice_parts(lo, hi, target, &nf, &e);
  const double step = tick_value(1.0, nf, e);
  std::vector<double> t;
  for (double k = std::ceil(lo / step - 1e-9); t.size() < 1000; k += 1.0) {
    const double v = tick_value(k, nf, e);
    if (v > hi + step * 1e-9) break;
    t.push_back(v == 0.0 ? 0.0 : v);
  }
  return t;
}

std::string format_tick(double v, double step) {
  char buf[64];
  if (v == 0.0) v = 0.0;  // no "-0"
  const double a = std::abs(v);
  if (v != 0.0 && (a >= 1e6 || a < 1e-4 || step < 1e-4)) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    const int dec = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", dec, v);
  }
  return buf;
}

namespace {

std::string superscript(int k) {
  static const char* digits[10] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string s = k < 0 ? "⁻" : "";
  const std::string d = std::to_string(std::abs(k));
  for (const char c : d) s += digits[c - '0'];
  return s;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
  }
  bool valid() const { return lo <= hi; }
};

double y_of(double y, bool log_y) {
  if (!log_y) return y;
  return y > 0.0 ? std::log10(y) : std::numeric_limits<double>::quiet_NaN();
}

std::pair<double, double> fix_range(Range r, double pad_frac) {
  if (!r.valid()) return {0.0, 1.0};
  if (r.hi - r.lo < 1e-12 * std::max(1.0, std::abs(r.lo))) {
    const double d = std::max(0.5, 0.1 * std::abs(r.lo));
    return {r.lo - d, r.hi + d};
  }
  const double pad = (r.hi - r.lo) * pad_frac;
  return {r.lo - pad, r.hi + pad};
}

double text_width_est(const std::string& s, double size) {
  std::size_t n = 0;
  for (const char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;  // code points
  return 0.6 * size * static_cast<double>(n);
}

void check_series_lengths(const PlotSpec& spec) {
  for (const Series& s : spec.series) {
    if (s.xs.size() != s.ys.size())
      throw std::invalid_argument("PlotSpec: series '" + s.label + "' has " + std::to_string(s.xs.size()) + " xs and " +
                                  std::to_string(s.ys.size()) + " ys");
  }
}

// Data extent of the panel (y in log10 space when log_y).
struct Extent {
  double x0, x1, y0, y1;
};

Extent data_extent(const PlotSpec& spec) {
  const bool log_y = spec.log_y;
  Range rx, ry;
  for (const Series& s : spec.series) {
    for (std::size_t i = 0; i < s.xs.size(); ++i) {
      const double y = y_of(s.ys[i], log_y);
      if (std::isfinite(s.xs[i]) && std::isfinite(y)) { rx.add(s.xs[i]); ry.add(y); }
    }
  }
  for (const HLine& h : spec.hlines) ry.add(y_of(h.y, log_y));
  auto [x0, x1] = spec.x_range ? *spec.x_range : fix_range(rx, 0.0);
  auto [y0, y1] = spec.y_range ? std::pair{y_of(spec.y_range->first, log_y), y_of(spec.y_range->second, log_y)}
                               : fix_range(ry, 0.05);
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!std::isfinite(y0) || !std::isfinite(y1) || !(y1 > y0)) { y0 = 0.0; y1 = 1.0; }
  return {x0, x1, y0, y1};
}

using YTicks = std::vector<std::pair<double, std::string>>;

// Decades when at least two fit, else 1-2-5 steps inside the decades.
YTicks log_y_ticks(double y0, double y1) {
  YTicks yt;
  for (double k = std::ceil(y0); k <= y1; k += 1.0) yt.emplace_back(k, "10" + superscript(static_cast<int>(k)));
  if (yt.size() < 2) {
    yt.clear();
    for (double k = std::floor(y0); k <= y1; k += 1.0)
      for (const double m : {1.0, 2.0, 5.0}) {
        const double v = std::log10(m) + k;
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", m * std::pow(10.0, k));
        if (v >= y0 && v <= y1) yt.emplace_back(v, buf);
      }
  }
  return yt;
}

YTicks y_ticks(const Extent& ex, bool log_y, const Rect& area) {
  if (log_y) return log_y_ticks(ex.y0, ex.y1);
  YTicks yt;
  const int target = std::max(3, static_cast<int>(area.height() / 70.0));
  const double ystep = nice_step(ex.y0, ex.y1, target);
  for (const double v : nice_ticks(ex.y0, ex.y1, target)) yt.emplace_back(v, format_tick(v, ystep));
  return yt;
}

struct LegendEntry {
  std::string label;
  LineStyle line;
  std::vector<Color> swatches;
  bool marker = false;
};

struct Legend {
  int labelled = 0;
  bool collapsed = false;  ///< more labelled series than legend_max_entries: one entry for the bundle
  std::vector<LegendEntry> entries;
  double lfs = 0.0, row = 0.0, sample = 0.0, pad = 0.0;
  double bw = 0.0, bh = 0.0;  ///< box size, px
};

// One entry for the bundle: its size and a colour scale of (up to 32 of) its colours.
LegendEntry bundle_entry(const PlotSpec& spec, int labelled) {
  LegendEntry e{spec.legend_group + " (" + std::to_string(labelled) + ")", {}, {}};
  std::vector<Color> all;
  for (std::size_t k = 0; k < spec.series.size(); ++k)
    if (!spec.series[k].label.empty()) all.push_back(spec.series[k].color.value_or(categorical(static_cast<int>(k))));
  const std::size_t m = std::min<std::size_t>(all.size(), 32);
  for (std::size_t q = 0; q < m; ++q) e.swatches.push_back(all[q * all.size() / m]);
  return e;
}

// Entries and box size come before the layout: a legend that fits nowhere inside the plot gets a strip.
Legend make_legend(const PlotSpec& spec, double fs) {
  Legend lg;
  for (const Series& s : spec.series) lg.labelled += s.label.empty() ? 0 : 1;
  lg.collapsed = lg.labelled > spec.legend_max_entries;
  if (spec.legend && lg.collapsed) {
    lg.entries.push_back(bundle_entry(spec, lg.labelled));
  } else if (spec.legend) {
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const Series& s = spec.series[k];
      if (!s.label.empty())
        lg.entries.push_back({s.label, LineStyle{s.color.value_or(categorical(static_cast<int>(k))), std::max(1.5f, s.width), s.dashed, 7.0f, 4.0f},
                              {}, s.markers});
    }
  }
  if (spec.legend)
    for (const HLine& h : spec.hlines)
      if (!h.label.empty()) lg.entries.push_back({h.label, LineStyle{h.color, 1.5f, h.dashed, 7.0f, 4.0f}, {}});
  lg.lfs = 0.9 * fs;
  lg.row = 1.45 * lg.lfs;
  lg.sample = 2.2 * lg.lfs;
  lg.pad = 0.5 * lg.lfs;
  double lw = 0.0;
  for (const LegendEntry& e : lg.entries)
    lw = std::max(lw, text_width_est(e.label, lg.lfs) + (e.swatches.empty() ? lg.sample : 2.0 * lg.sample));
  lg.bw = std::round(lg.pad * 3 + lw);
  lg.bh = std::round(lg.pad * 2 + lg.row * static_cast<double>(lg.entries.size()));
  return lg;
}

// Everything the drawing stages share: font, extent, ticks and the pixel layout.
struct PlotFrame {
  double fs = 0.0;
  bool log_y = false;
  Extent ex{};
  std::vector<double> xt;
  double xstep = 0.0;
  YTicks yt;
  double left = 0.0, top = 0.0, bottom = 0.0;
  Rect plot;
  View view;

  Rect plot_rect(double right) const {
    return Rect{{std::floor(left) + 0.5, std::floor(top) + 0.5}, {std::floor(std::max(right, left + 10.0)) + 0.5, std::floor(bottom) + 0.5}};
  }
  void set_plot(const Rect& r) {
    plot = r;
    view.pixels = r;
  }
};

PlotFrame lay_out_plot(const PlotSpec& spec, const Rect& area, const PlotStyle& style) {
  PlotFrame F;
  F.fs = style.font_px > 0 ? style.font_px : std::clamp(area.height() / 38.0, 10.0, 16.0);
  F.log_y = spec.log_y;
  F.ex = data_extent(spec);
  const Extent& ex = F.ex;
  const double fs = F.fs;
  F.xt = nice_ticks(ex.x0, ex.x1, std::max(3, static_cast<int>(area.width() / 110.0)));
  F.xstep = nice_step(ex.x0, ex.x1, std::max(3, static_cast<int>(area.width() / 110.0)));
  F.yt = y_ticks(ex, F.log_y, area);

  double ylab_w = 0.0;
  for (const auto& [v, s] : F.yt) ylab_w = std::max(ylab_w, text_width_est(s, fs));
  F.left = area.min.x() + style.tick_px + 6.0 + ylab_w + (spec.y_label.empty() ? 6.0 : 1.6 * fs + 6.0);
  const double right_full = area.max.x() - std::max(12.0, 0.5 * text_width_est(format_tick(F.xt.empty() ? ex.x1 : F.xt.back(), F.xstep), fs));
  F.top = area.min.y() + (spec.title.empty() && spec.panel.empty() ? 0.8 * fs : 2.2 * fs);
  F.bottom = area.max.y() - (style.tick_px + 4.0 + 1.3 * fs + (spec.x_label.empty() ? 6.0 : 1.5 * fs + 4.0));
  F.view.world = {{ex.x0, ex.y0}, {ex.x1, ex.y1}};
  F.set_plot(F.plot_rect(right_full));
  return F;
}

// Liang–Barsky clip of segment ab against g.
bool segment_hits(Vec2 a, Vec2 b, const Rect& g) {
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - g.min.x(), g.max.x() - a.x(), a.y() - g.min.y(), g.max.y() - a.y()};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0.0) t0 = std::max(t0, t); else t1 = std::min(t1, t);
    }
  }
  return t0 <= t1;
}

// Does a box (px, grown by 4) touch any drawn data: series segments, markers, hlines?
bool box_touches_data(const Rect& box, const PlotSpec& spec, const PlotFrame& F) {
  const Rect g{box.min - Vec2(4.0, 4.0), box.max + Vec2(4.0, 4.0)};
  const Rect& plot = F.plot;
  for (const HLine& h : spec.hlines) {
    const double y = y_of(h.y, F.log_y);
    if (std::isfinite(y) && segment_hits(F.view.to_pixels({F.ex.x0, y}), F.view.to_pixels({F.ex.x1, y}), g)) return true;
  }
  for (const Series& s : spec.series) {
    bool have = false;
    Vec2 prev;
    for (std::size_t i = 0; i < s.xs.size(); ++i) {
      const double y = y_of(s.ys[i], F.log_y);
      if (!std::isfinite(s.xs[i]) || !std::isfinite(y)) { have = false; continue; }
      Vec2 p = F.view.to_pixels({s.xs[i], y});
      p = Vec2(std::clamp(p.x(), plot.min.x(), plot.max.x()), std::clamp(p.y(), plot.min.y(), plot.max.y()));  // clipped like the drawing
      if (segment_hits(have ? prev : p, p, g)) return true;
      prev = p;
      have = true;
    }
  }
  return false;
}

// The legend's top-left corner: a corner (or border spot) of the plot where it covers no data, else a strip
// right of the axes (which narrows F's plot).
Vec2 place_legend(const Legend& lg, const PlotSpec& spec, const Rect& area, PlotFrame& F) {
  const Rect& plot = F.plot;
  const double bw = lg.bw, bh = lg.bh;
  const double in = 8.0;
  const double xr = std::round(plot.max.x() - in - bw) + 0.5, xl = std::round(plot.min.x() + in) + 0.5;
  const double yt0 = std::round(plot.min.y() + in) + 0.5, yb = std::round(plot.max.y() - in - bh) + 0.5;
  const double xc = std::round(0.5 * (plot.min.x() + plot.max.x() - bw)) + 0.5;
  std::vector<Vec2> cands;
  if (xl <= xr && yt0 <= yb) {
    cands = {Vec2(xr, yt0), Vec2(xl, yt0), Vec2(xr, yb), Vec2(xl, yb), Vec2(xc, yt0), Vec2(xc, yb)};
    for (double y = yt0 + 8.0; y < yb; y += 8.0)  // then down the right, left and middle
      for (const double x : {xr, xl, xc}) cands.emplace_back(x, y);
  }
  for (const Vec2& c : cands)
    if (!box_touches_data(Rect{c, c + Vec2(bw, bh)}, spec, F)) return c;
  F.set_plot(F.plot_rect(area.max.x() - bw - 16.0));
  return Vec2(std::round(F.plot.max.x() + 10.0) + 0.5, yt0);
}

void draw_background(Scene& scene, const Rect& area, const PlotStyle& style, const PlotFrame& F) {
  const Rect& plot = F.plot;
  Layer& bg = scene.add_layer("plot.background", Space::Screen);
  bg.items.push_back(Polygon{{area.min, {area.max.x(), area.min.y()}, area.max, {area.min.x(), area.max.y()}}, style.background});
  for (const double v : F.xt) {
    const double px = F.view.to_pixels({v, F.ex.y0}).x();
    bg.items.push_back(Segment{{px, plot.min.y()}, {px, plot.max.y()}, LineStyle{style.grid, 1.0f}});
  }
  for (const auto& [v, s] : F.yt) {
    const double py = F.view.to_pixels({F.ex.x0, v}).y();
    bg.items.push_back(Segment{{plot.min.x(), py}, {plot.max.x(), py}, LineStyle{style.grid, 1.0f}});
  }
}

// The series as polylines broken at NaNs (a lone point becomes a dot), plus its markers in screen space.
void draw_series(Layer& data, std::vector<Item>& markers, const Series& s, Color c, const LineStyle& ls, const PlotFrame& F) {
  Polyline cur{{}, ls};
  for (std::size_t i = 0; i <= s.xs.size(); ++i) {
    const bool end = i == s.xs.size();
    const double y = end ? 0.0 : y_of(s.ys[i], F.log_y);
    if (end || !std::isfinite(s.xs[i]) || !std::isfinite(y)) {
      if (cur.points.size() == 1) data.items.push_back(Disc{cur.points[0], 0.5 * s.width / F.view.scale_x(), c});
      if (cur.points.size() > 1) data.items.push_back(cur);
      cur.points.clear();
      continue;
    }
    cur.points.emplace_back(s.xs[i], y);
  }
  if (s.markers)
    for (std::size_t i = 0; i < s.xs.size(); ++i) {
      const double y = y_of(s.ys[i], F.log_y);
      if (std::isfinite(s.xs[i]) && std::isfinite(y)) {
        const Vec2 px = F.view.to_pixels({s.xs[i], y});
        markers.push_back(Disc{px, s.marker_px, c});
        markers.push_back(Circle{px, s.marker_px, LineStyle{{255, 255, 255, 255}, 1.0f}});
      }
    }
}

// A band as filled polygons (hi forward, lo back), one per finite run of points.
void draw_band(Layer& data, const Band& b, const PlotFrame& F) {
  Color fill = b.color;
  fill.a = static_cast<std::uint8_t>(std::lround(fill.a * std::clamp(b.opacity, 0.0f, 1.0f)));
  std::size_t start = 0;
  for (std::size_t i = 0; i <= b.xs.size(); ++i) {
    const bool ok = i < b.xs.size() && std::isfinite(b.xs[i]) && std::isfinite(y_of(b.lo[i], F.log_y)) &&
                    std::isfinite(y_of(b.hi[i], F.log_y));
    if (ok) continue;
    if (i - start >= 2) {
      Polygon poly{{}, fill};
      for (std::size_t k = start; k < i; ++k) poly.points.emplace_back(b.xs[k], y_of(b.hi[k], F.log_y));
      for (std::size_t k = i; k-- > start;) poly.points.emplace_back(b.xs[k], y_of(b.lo[k], F.log_y));
      data.items.push_back(poly);
    }
    start = i + 1;
  }
}

void draw_data(Scene& scene, const PlotSpec& spec, const Legend& lg, const PlotFrame& F) {
  const Rect& plot = F.plot;
  std::vector<Item> markers;  // screen space (round whatever the axes' aspect), above the lines
  Layer& data = scene.add_layer("plot.data", Space::World);
  data.view = F.view;
  data.clip = Rect{{plot.min.x() - 0.5, plot.min.y() - 0.5}, {plot.max.x() + 0.5, plot.max.y() + 0.5}};
  for (const Band& b : spec.bands) draw_band(data, b, F);
  for (const HLine& h : spec.hlines) {
    const double y = y_of(h.y, F.log_y);
    if (std::isfinite(y)) data.items.push_back(Segment{{F.ex.x0, y}, {F.ex.x1, y}, LineStyle{h.color, 1.5f, h.dashed, 7.0f, 4.0f}});
  }
  // Many series: thinner, translucent lines so the bundle reads as a band, not a solid blot.
  const bool collapsed = lg.collapsed;
  const double fade = collapsed ? std::clamp(std::sqrt(static_cast<double>(spec.legend_max_entries) / lg.labelled), 0.35, 1.0) : 1.0;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& s = spec.series[k];
    Color c = s.color.value_or(categorical(static_cast<int>(k)));
    if (collapsed && !s.label.empty()) c.a = static_cast<std::uint8_t>(std::lround(c.a * fade));
    const LineStyle ls{c, collapsed && !s.label.empty() ? std::min(s.width, 1.2f) : s.width, s.dashed, 7.0f, 4.0f};
    draw_series(data, markers, s, c, ls, F);
  }
  if (!markers.empty()) {
    Layer& mk = scene.add_layer("plot.markers", Space::Screen);
    mk.clip = Rect{{plot.min.x() - 6.0, plot.min.y() - 6.0}, {plot.max.x() + 6.0, plot.max.y() + 6.0}};
    mk.items = std::move(markers);
  }
}

void draw_axes(Scene& scene, const PlotSpec& spec, const Rect& area, const PlotStyle& style, const PlotFrame& F) {
  const Rect& plot = F.plot;
  const float fs = static_cast<float>(F.fs);
  Layer& ax = scene.add_layer("plot.axes", Space::Screen);
  const LineStyle axis{style.axis, 1.0f};
  ax.items.push_back(Polyline{{plot.min, {plot.max.x(), plot.min.y()}, plot.max, {plot.min.x(), plot.max.y()}}, axis, true});
  for (const double v : F.xt) {
    const double px = F.view.to_pixels({v, F.ex.y0}).x();
    ax.items.push_back(Segment{{px, plot.max.y()}, {px, plot.max.y() + style.tick_px}, axis});
    Text t{{px, plot.max.y() + style.tick_px + 3.0}, format_tick(v, F.xstep), fs, style.axis, HAlign::Center, VAlign::Top};
    ax.items.push_back(t);
  }
  for (const auto& [v, s] : F.yt) {
    const double py = F.view.to_pixels({F.ex.x0, v}).y();
    ax.items.push_back(Segment{{plot.min.x() - style.tick_px, py}, {plot.min.x(), py}, axis});
    ax.items.push_back(Text{{plot.min.x() - style.tick_px - 4.0, py}, s, fs, style.axis, HAlign::Right, VAlign::Middle});
  }
  const double cx = 0.5 * (plot.min.x() + plot.max.x()), cy = 0.5 * (plot.min.y() + plot.max.y());
  if (!spec.x_label.empty())
    ax.items.push_back(Text{{cx, area.max.y() - 4.0}, spec.x_label, fs, style.axis, HAlign::Center, VAlign::Bottom});
  if (!spec.y_label.empty())
    ax.items.push_back(Text{{area.min.x() + 4.0, cy}, spec.y_label, fs, style.axis, HAlign::Center, VAlign::Top, 90.0f});
  if (!spec.title.empty())
    ax.items.push_back(Text{{cx, area.min.y() + 0.5 * F.fs}, spec.title, static_cast<float>(1.15 * F.fs), style.axis, HAlign::Center, VAlign::Top});
  if (!spec.panel.empty())
    ax.items.push_back(Text{{area.min.x() + 6.0, area.min.y() + 0.4 * F.fs}, spec.panel, static_cast<float>(1.25 * F.fs), style.axis,
                            HAlign::Left, VAlign::Top});
}

// One legend row at height y: its line sample (or colour scale) and label.
void draw_legend_entry(Layer& layer, const LegendEntry& e, double xs, double y, const Legend& lg, const PlotStyle& style) {
  const double sample = lg.sample;
  const double sw = e.swatches.empty() ? sample : 2.0 * sample;
  if (e.swatches.empty()) {
    layer.items.push_back(Segment{{xs, y}, {xs + sample, y}, e.line});
    if (e.marker) layer.items.push_back(Disc{{xs + 0.5 * sample, y}, 3.5, e.line.color});
  } else {
    const double w = sw / static_cast<double>(e.swatches.size());
    for (std::size_t k = 0; k < e.swatches.size(); ++k)
      layer.items.emplace_back(Segment{{xs + w * k, y}, {xs + w * (k + 1), y}, LineStyle{e.swatches[k], 6.0f}});
  }
  layer.items.push_back(Text{{xs + sw + lg.pad, y}, e.label, static_cast<float>(lg.lfs), style.axis, HAlign::Left, VAlign::Middle});
}

void draw_legend(Scene& scene, const Legend& lg, Vec2 b0, const PlotStyle& style) {
  const double bw = lg.bw, bh = lg.bh;
  Layer& layer = scene.add_layer("plot.legend", Space::Screen);
  layer.items.push_back(Polygon{{b0, {b0.x() + bw, b0.y()}, {b0.x() + bw, b0.y() + bh}, {b0.x(), b0.y() + bh}},
                                {255, 255, 255, 235}, LineStyle{{160, 160, 160, 255}, 1.0f}});
  for (std::size_t i = 0; i < lg.entries.size(); ++i)
    draw_legend_entry(layer, lg.entries[i], b0.x() + lg.pad, b0.y() + lg.pad + lg.row * (static_cast<double>(i) + 0.5), lg, style);
}

}  // namespace

void append_plot(Scene& scene, const PlotSpec& spec, const Rect& area, const PlotStyle& style) {
  check_series_lengths(spec);
  PlotFrame F = lay_out_plot(spec, area, style);
  const Legend lg = make_legend(spec, F.fs);
  const Vec2 b0 = lg.entries.empty() ? Vec2(0.0, 0.0) : place_legend(lg, spec, area, F);
  draw_background(scene, area, style, F);
  draw_data(scene, spec, lg, F);
  draw_axes(scene, spec, area, style, F);
  if (!lg.entries.empty()) draw_legend(scene, lg, b0, style);
}

Scene build_plot_scene(const PlotSpec& spec, int width, int height) {
  Scene s;
  s.width = width;
  s.height = height;
  append_plot(s, spec, Rect{{0.0, 0.0}, {static_cast<double>(width), static_cast<double>(height)}});
  return s;
}

std::string panel_tag(std::size_t index) {
  std::string s = "(";
  if (index >= 26) s += static_cast<char>('a' + index / 26 - 1);
  s += static_cast<char>('a' + index % 26);
  return s + ")";
}

Scene build_figure(std::span<const PlotSpec> panels, int cols, int width, int height) {
  if (cols < 1) throw std::invalid_argument("build_figure: cols = " + std::to_string(cols) + " (need >= 1)");
  Scene s;
  s.width = width;
  s.height = height;
  if (panels.empty()) return s;
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  const double cw = static_cast<double>(width) / cols, ch = static_cast<double>(height) / rows;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    PlotSpec p = panels[i];
    if (p.panel.empty() && panels.size() > 1) p.panel = panel_tag(i);
    append_plot(s, p, Rect{{std::round(c * cw), std::round(r * ch)}, {std::round((c + 1) * cw), std::round((r + 1) * ch)}});
  }
  return s;
}

}  // namespace flockbox::render
