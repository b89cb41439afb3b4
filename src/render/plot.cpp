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

}  // namespace

void append_plot(Scene& scene, const PlotSpec& spec, const Rect& area, const PlotStyle& style) {
  for (const Series& s : spec.series) {
    if (s.xs.size() != s.ys.size())
      throw std::invalid_argument("PlotSpec: series '" + s.label + "' has " + std::to_string(s.xs.size()) + " xs and " +
                                  std::to_string(s.ys.size()) + " ys");
  }
  const double fs = style.font_px > 0 ? style.font_px : std::clamp(area.height() / 38.0, 10.0, 16.0);
  const bool log_y = spec.log_y;

  // Ranges (y in log10 space when log_y).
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

  // Ticks.
  const std::vector<double> xt = nice_ticks(x0, x1, std::max(3, static_cast<int>(area.width() / 110.0)));
  const double xstep = nice_step(x0, x1, std::max(3, static_cast<int>(area.width() / 110.0)));
  std::vector<std::pair<double, std::string>> yt;
  if (log_y) {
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
  } else {
    const int target = std::max(3, static_cast<int>(area.height() / 70.0));
    const double ystep = nice_step(y0, y1, target);
    for (const double v : nice_ticks(y0, y1, target)) yt.emplace_back(v, format_tick(v, ystep));
  }

  // Legend entries (before the layout: a legend that fits nowhere inside the plot gets a strip).
  int labelled = 0;
  for (const Series& s : spec.series) labelled += s.label.empty() ? 0 : 1;
  const bool collapsed = labelled > spec.legend_max_entries;
  struct Entry { std::string label; LineStyle line; std::vector<Color> swatches; bool marker = false; };
  std::vector<Entry> entries;
  if (spec.legend && collapsed) {
    // One entry for the bundle: its size and a colour scale of (up to 32 of) its colours.
    Entry e{spec.legend_group + " (" + std::to_string(labelled) + ")", {}, {}};
    std::vector<Color> all;
    for (std::size_t k = 0; k < spec.series.size(); ++k)
      if (!spec.series[k].label.empty()) all.push_back(spec.series[k].color.value_or(categorical(static_cast<int>(k))));
    const std::size_t m = std::min<std::size_t>(all.size(), 32);
    for (std::size_t q = 0; q < m; ++q) e.swatches.push_back(all[q * all.size() / m]);
    entries.push_back(e);
  } else if (spec.legend) {
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const Series& s = spec.series[k];
      if (!s.label.empty())
        entries.push_back({s.label, LineStyle{s.color.value_or(categorical(static_cast<int>(k))), std::max(1.5f, s.width), s.dashed, 7.0f, 4.0f},
                           {}, s.markers});
    }
  }
  if (spec.legend)
    for (const HLine& h : spec.hlines)
      if (!h.label.empty()) entries.push_back({h.label, LineStyle{h.color, 1.5f, h.dashed, 7.0f, 4.0f}, {}});
  const double lfs = 0.9 * fs, row = 1.45 * lfs, sample = 2.2 * lfs, pad = 0.5 * lfs;
  double lw = 0.0;
  for (const Entry& e : entries) lw = std::max(lw, text_width_est(e.label, lfs) + (e.swatches.empty() ? sample : 2.0 * sample));
  const double bw = std::round(pad * 3 + lw), bh = std::round(pad * 2 + row * static_cast<double>(entries.size()));

  // Layout in px.
  double ylab_w = 0.0;
  for (const auto& [v, s] : yt) ylab_w = std::max(ylab_w, text_width_est(s, fs));
  const double left = area.min.x() + style.tick_px + 6.0 + ylab_w + (spec.y_label.empty() ? 6.0 : 1.6 * fs + 6.0);
  const double right_full = area.max.x() - std::max(12.0, 0.5 * text_width_est(format_tick(xt.empty() ? x1 : xt.back(), xstep), fs));
  const double top = area.min.y() + (spec.title.empty() && spec.panel.empty() ? 0.8 * fs : 2.2 * fs);
  const double bottom = area.max.y() - (style.tick_px + 4.0 + 1.3 * fs + (spec.x_label.empty() ? 6.0 : 1.5 * fs + 4.0));
  auto plot_rect = [&](double right) {
    return Rect{{std::floor(left) + 0.5, std::floor(top) + 0.5}, {std::floor(std::max(right, left + 10.0)) + 0.5, std::floor(bottom) + 0.5}};
  };
  Rect plot = plot_rect(right_full);
  View view;
  view.world = {{x0, y0}, {x1, y1}};
  view.pixels = plot;
  Vec2 b0(0.0, 0.0);
  if (!entries.empty()) {
    // Does a box (px, grown by 4) touch any drawn data: series segments, markers, hlines?
    auto touches = [&](const Rect& box) {
      const Rect g{box.min - Vec2(4.0, 4.0), box.max + Vec2(4.0, 4.0)};
      auto seg_hits = [&](Vec2 a, Vec2 b) {  // Liang–Barsky clip of segment ab against g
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
      };
      for (const HLine& h : spec.hlines) {
        const double y = y_of(h.y, log_y);
        if (std::isfinite(y) && seg_hits(view.to_pixels({x0, y}), view.to_pixels({x1, y}))) return true;
      }
      for (const Series& s : spec.series) {
        bool have = false;
        Vec2 prev;
        for (std::size_t i = 0; i < s.xs.size(); ++i) {
          const double y = y_of(s.ys[i], log_y);
          if (!std::isfinite(s.xs[i]) || !std::isfinite(y)) { have = false; continue; }
          Vec2 p = view.to_pixels({s.xs[i], y});
          p = Vec2(std::clamp(p.x(), plot.min.x(), plot.max.x()), std::clamp(p.y(), plot.min.y(), plot.max.y()));  // clipped like the drawing
          if (seg_hits(have ? prev : p, p)) return true;
          prev = p;
          have = true;
        }
      }
      return false;
    };
    const double in = 8.0;
    const double xr = std::round(plot.max.x() - in - bw) + 0.5, xl = std::round(plot.min.x() + in) + 0.5;
    const double yt0 = std::round(plot.min.y() + in) + 0.5, yb = std::round(plot.max.y() - in - bh) + 0.5;
    const double xc = std::round(0.5 * (plot.min.x() + plot.max.x() - bw)) + 0.5;
    bool placed = false;
    std::vector<Vec2> cands;
    if (xl <= xr && yt0 <= yb) {
      cands = {Vec2(xr, yt0), Vec2(xl, yt0), Vec2(xr, yb), Vec2(xl, yb), Vec2(xc, yt0), Vec2(xc, yb)};
      for (double y = yt0 + 8.0; y < yb; y += 8.0)  // then down the right, left and middle
        for (const double x : {xr, xl, xc}) cands.emplace_back(x, y);
    }
    for (const Vec2& c : cands)
      if (!touches(Rect{c, c + Vec2(bw, bh)})) {
        b0 = c;
        placed = true;
        break;
      }
    if (!placed) {  // no free corner: a strip right of the axes
      plot = plot_rect(area.max.x() - bw - 16.0);
      view.pixels = plot;
      b0 = Vec2(std::round(plot.max.x() + 10.0) + 0.5, yt0);
    }
  }

  Layer& bg = scene.add_layer("plot.background", Space::Screen);
  bg.items.push_back(Polygon{{area.min, {area.max.x(), area.min.y()}, area.max, {area.min.x(), area.max.y()}}, style.background});
  for (const double v : xt) {
    const double px = view.to_pixels({v, y0}).x();
    bg.items.push_back(Segment{{px, plot.min.y()}, {px, plot.max.y()}, LineStyle{style.grid, 1.0f}});
  }
  for (const auto& [v, s] : yt) {
    const double py = view.to_pixels({x0, v}).y();
    bg.items.push_back(Segment{{plot.min.x(), py}, {plot.max.x(), py}, LineStyle{style.grid, 1.0f}});
  }

  std::vector<Item> markers;  // screen space (round whatever the axes' aspect), above the lines
  Layer& data = scene.add_layer("plot.data", Space::World);
  data.view = view;
  data.clip = Rect{{plot.min.x() - 0.5, plot.min.y() - 0.5}, {plot.max.x() + 0.5, plot.max.y() + 0.5}};
  for (const HLine& h : spec.hlines) {
    const double y = y_of(h.y, log_y);
    if (std::isfinite(y)) data.items.push_back(Segment{{x0, y}, {x1, y}, LineStyle{h.color, 1.5f, h.dashed, 7.0f, 4.0f}});
  }
  // Many series: thinner, translucent lines so the bundle reads as a band, not a solid blot.
  const double fade = collapsed ? std::clamp(std::sqrt(static_cast<double>(spec.legend_max_entries) / labelled), 0.35, 1.0) : 1.0;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& s = spec.series[k];
    Color c = s.color.value_or(categorical(static_cast<int>(k)));
    if (collapsed && !s.label.empty()) c.a = static_cast<std::uint8_t>(std::lround(c.a * fade));
    const LineStyle ls{c, collapsed && !s.label.empty() ? std::min(s.width, 1.2f) : s.width, s.dashed, 7.0f, 4.0f};
    Polyline cur{{}, ls};
    for (std::size_t i = 0; i <= s.xs.size(); ++i) {
      const bool end = i == s.xs.size();
      const double y = end ? 0.0 : y_of(s.ys[i], log_y);
      if (end || !std::isfinite(s.xs[i]) || !std::isfinite(y)) {
        if (cur.points.size() == 1) data.items.push_back(Disc{cur.points[0], 0.5 * s.width / view.scale_x(), c});
        if (cur.points.size() > 1) data.items.push_back(cur);
        cur.points.clear();
        continue;
      }
      cur.points.emplace_back(s.xs[i], y);
    }
    if (s.markers)
      for (std::size_t i = 0; i < s.xs.size(); ++i) {
        const double y = y_of(s.ys[i], log_y);
        if (std::isfinite(s.xs[i]) && std::isfinite(y)) {
          const Vec2 px = view.to_pixels({s.xs[i], y});
          markers.push_back(Disc{px, s.marker_px, c});
          markers.push_back(Circle{px, s.marker_px, LineStyle{{255, 255, 255, 255}, 1.0f}});
        }
      }
  }

  if (!markers.empty()) {
    Layer& mk = scene.add_layer("plot.markers", Space::Screen);
    mk.clip = Rect{{plot.min.x() - 6.0, plot.min.y() - 6.0}, {plot.max.x() + 6.0, plot.max.y() + 6.0}};
    mk.items = std::move(markers);
  }
  Layer& ax = scene.add_layer("plot.axes", Space::Screen);
  const LineStyle axis{style.axis, 1.0f};
  ax.items.push_back(Polyline{{plot.min, {plot.max.x(), plot.min.y()}, plot.max, {plot.min.x(), plot.max.y()}}, axis, true});
  for (const double v : xt) {
    const double px = view.to_pixels({v, y0}).x();
    ax.items.push_back(Segment{{px, plot.max.y()}, {px, plot.max.y() + style.tick_px}, axis});
    Text t{{px, plot.max.y() + style.tick_px + 3.0}, format_tick(v, xstep), static_cast<float>(fs), style.axis, HAlign::Center, VAlign::Top};
    ax.items.push_back(t);
  }
  for (const auto& [v, s] : yt) {
    const double py = view.to_pixels({x0, v}).y();
    ax.items.push_back(Segment{{plot.min.x() - style.tick_px, py}, {plot.min.x(), py}, axis});
    ax.items.push_back(Text{{plot.min.x() - style.tick_px - 4.0, py}, s, static_cast<float>(fs), style.axis, HAlign::Right, VAlign::Middle});
  }
  const double cx = 0.5 * (plot.min.x() + plot.max.x()), cy = 0.5 * (plot.min.y() + plot.max.y());
  if (!spec.x_label.empty())
    ax.items.push_back(Text{{cx, area.max.y() - 4.0}, spec.x_label, static_cast<float>(fs), style.axis, HAlign::Center, VAlign::Bottom});
  if (!spec.y_label.empty())
    ax.items.push_back(Text{{area.min.x() + 4.0, cy}, spec.y_label, static_cast<float>(fs), style.axis, HAlign::Center, VAlign::Top, 90.0f});
  if (!spec.title.empty())
    ax.items.push_back(Text{{cx, area.min.y() + 0.5 * fs}, spec.title, static_cast<float>(1.15 * fs), style.axis, HAlign::Center, VAlign::Top});
  if (!spec.panel.empty())
    ax.items.push_back(Text{{area.min.x() + 6.0, area.min.y() + 0.4 * fs}, spec.panel, static_cast<float>(1.25 * fs), style.axis,
                            HAlign::Left, VAlign::Top});

  // Legend: a corner (or border spot) of the plot where it covers no data, else the strip on the right.
  if (!entries.empty()) {
    Layer& lg = scene.add_layer("plot.legend", Space::Screen);
    lg.items.push_back(Polygon{{b0, {b0.x() + bw, b0.y()}, {b0.x() + bw, b0.y() + bh}, {b0.x(), b0.y() + bh}},
                               {255, 255, 255, 235}, LineStyle{{160, 160, 160, 255}, 1.0f}});
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const double y = b0.y() + pad + row * (static_cast<double>(i) + 0.5);
      const double xs = b0.x() + pad;
      const Entry& e = entries[i];
      const double sw = e.swatches.empty() ? sample : 2.0 * sample;
      if (e.swatches.empty()) {
        lg.items.push_back(Segment{{xs, y}, {xs + sample, y}, e.line});
        if (e.marker) lg.items.push_back(Disc{{xs + 0.5 * sample, y}, 3.5, e.line.color});
      } else {
        const double w = sw / static_cast<double>(e.swatches.size());
        for (std::size_t k = 0; k < e.swatches.size(); ++k)
          lg.items.push_back(Segment{{xs + w * k, y}, {xs + w * (k + 1), y}, LineStyle{e.swatches[k], 6.0f}});
      }
      lg.items.push_back(Text{{xs + sw + pad, y}, e.label, static_cast<float>(lfs), style.axis, HAlign::Left, VAlign::Middle});
    }
  }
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
