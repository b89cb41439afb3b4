// Nice ticks, tick labels and plot scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "render/plot.hpp"
#include "render/renderer.hpp"

using namespace flockbox;
using namespace flockbox::render;

namespace {

bool is_nice(double step) {
  const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double f = step / mag;
  return std::abs(f - 1) < 1e-9 || std::abs(f - 2) < 1e-9 || std::abs(f - 5) < 1e-9 || std::abs(f - 10) < 1e-9;
}

}  // namespace

TEST(Plot, TicksAreNiceAndCoverRange) {
  const std::pair<double, double> ranges[] = {{0, 1}, {0, 100}, {-3.7, 12.2}, {0.001, 0.0042}, {1e5, 3.3e5}, {-1, -0.2}, {0, 75}};
  for (const auto& [lo, hi] : ranges) {
    const auto t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.size(), 3u) << lo << " " << hi;
    ASSERT_LE(t.size(), 13u) << lo << " " << hi;
    const double step = t[1] - t[0];
    EXPECT_TRUE(is_nice(step)) << step;
    EXPECT_NEAR(step, nice_step(lo, hi, 6), 1e-12 * std::abs(step));
    EXPECT_GE(t.front(), lo - 1e-9 * step);
    EXPECT_LT(t.front(), lo + step);
    EXPECT_LE(t.back(), hi + 1e-9 * step);
    EXPECT_GT(t.back(), hi - step);
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_NEAR(t[i] / step, std::round(t[i] / step), 1e-6) << t[i];  // multiples of the step
      if (i) {
        EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
      }
    }
  }
  EXPECT_EQ(nice_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0}));
}

TEST(Plot, TickLabels) {
  EXPECT_EQ(format_tick(0.25, 0.05), "0.25");
  EXPECT_EQ(format_tick(1500, 500), "1500");
  EXPECT_EQ(format_tick(2, 0.5), "2.0");
  EXPECT_EQ(format_tick(-0.0, 0.1), "0.0");
  EXPECT_EQ(format_tick(1e-6, 1e-6), "1e-06");
}

TEST(Plot, SceneHasPanelLayersAndValidates) {
  PlotSpec p;
  p.title = "speed";
  p.series.push_back({"v", std::nullopt, {0, 1, 2}, {1, 2, 3}});
  const Scene s = build_plot_scene(p, 800, 600);
  EXPECT_EQ(s.width, 800);
  ASSERT_GE(s.layers.size(), 3u);
  EXPECT_EQ(s.layers[1].name, "plot.data");
  ASSERT_TRUE(s.layers[1].view.has_value());
  EXPECT_DOUBLE_EQ(s.layers[1].view->world.min.x(), 0.0);
  EXPECT_DOUBLE_EQ(s.layers[1].view->world.max.x(), 2.0);
  EXPECT_LT(s.layers[1].view->world.min.y(), 1.0);  // padded
  EXPECT_GT(s.layers[1].view->world.max.y(), 3.0);
  p.series[0].ys.pop_back();
  EXPECT_THROW(build_plot_scene(p, 800, 600), std::invalid_argument);
}

TEST(Plot, LegendCollapsesManySeries) {
  PlotSpec p;
  for (int k = 0; k < 25; ++k) p.series.push_back({"agent " + std::to_string(k + 1), std::nullopt, {0, 1}, {0.0 + k, 1.0 + k}});
  const Scene s = build_plot_scene(p, 800, 600);
  int texts = 0;
  for (const Layer& l : s.layers)
    if (l.name == "plot.legend")
      for (const Item& it : l.items) texts += std::holds_alternative<Text>(it) ? 1 : 0;
  EXPECT_EQ(texts, 1);
}

TEST(Plot, RendersSeriesPixelsInsidePlotArea) {
  PlotSpec p;
  p.title = "distance";
  p.x_label = "t [s]";
  p.y_label = "d [m]";
  p.series.push_back({"d", Color{255, 0, 0, 255}, {0, 10}, {0, 10}, false, 3.0f});
  p.hlines.push_back({5.0, "limit"});
  Renderer r;
  const Image img = r.render(build_plot_scene(p, 800, 600));
  ASSERT_EQ(img.width, 800);
  int red = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Color c = img.at(x, y);
      red += (c.r > 200 && c.g < 60 && c.b < 60) ? 1 : 0;
    }
  EXPECT_GT(red, 1000);  // a 3 px diagonal across most of the panel
  const Image log_img = [&] {
    p.log_y = true;
    p.series[0].ys = {1e-3, 10};
    return r.render(build_plot_scene(p, 800, 600));
  }();
  EXPECT_EQ(log_img.height, 600);
}

TEST(Plot, FigureGrid) {
  std::vector<PlotSpec> panels(3);
  for (auto& p : panels) p.series.push_back({"a", std::nullopt, {0, 1}, {0, 1}});
  const Scene s = build_figure(panels, 2, 1000, 700);
  EXPECT_EQ(s.width, 1000);
  int data_layers = 0;
  for (const Layer& l : s.layers) data_layers += l.name == "plot.data" ? 1 : 0;
  EXPECT_EQ(data_layers, 3);
  EXPECT_THROW(build_figure(panels, 0, 10, 10), std::invalid_argument);
}

namespace {
std::vector<std::string> texts_of(const Scene& s, const std::string& layer) {
  std::vector<std::string> out;
  for (const Layer& l : s.layers)
    if (l.name == layer)
      for (const Item& it : l.items)
        if (const auto* t = std::get_if<Text>(&it)) out.push_back(t->text);
  return out;
}
Renderer& plot_renderer() {
  static Renderer r;
  return r;
}
}  // namespace

TEST(Plot, CollapsedLegendNamesWhatTheSeriesAre) {
  PlotSpec p;
  p.legend_group = "edges";
  for (int k = 0; k < 28; ++k) p.series.push_back({"edge (0," + std::to_string(k + 1) + ")", std::nullopt, {0, 1}, {0.0 + k, 1.0 + k}});
  p.hlines.push_back({-1.0, "d_r"});
  const auto t = texts_of(build_plot_scene(p, 800, 600), "plot.legend");
  EXPECT_EQ(t, (std::vector<std::string>{"edges (28)", "d_r"}));
}

// Wherever the data lie, the legend box holds no data pixel: data fill the top right, then every
// corner (the legend then sits in a strip beside the axes).
TEST(Plot, LegendCoversNoData) {
  auto legend_box = [](const Scene& s) {
    for (const Layer& l : s.layers)
      if (l.name == "plot.legend") {
        const auto& pts = std::get<Polygon>(l.items.front()).points;
        return Rect{pts[0], pts[2]};
      }
    return Rect{{0, 0}, {0, 0}};
  };
  auto check = [&](const PlotSpec& p, const std::string& what) {
    Scene s = build_plot_scene(p, 640, 480);
    const Rect box = legend_box(s);
    ASSERT_GT(box.width(), 10.0) << what;
    std::erase_if(s.layers, [](const Layer& l) { return l.name == "plot.legend"; });
    const Image img = plot_renderer().render(s);
    long data = 0;
    for (int y = static_cast<int>(box.min.y()) - 1; y <= static_cast<int>(box.max.y()) + 1; ++y)
      for (int x = static_cast<int>(box.min.x()) - 1; x <= static_cast<int>(box.max.x()) + 1; ++x) {
        const Color c = img.at(x, y);
        const int hi = std::max({c.r, c.g, c.b}), lo = std::min({c.r, c.g, c.b});
        data += (hi - lo > 30 || hi < 200) ? 1 : 0;  // coloured or dark: not background, not grid grey
      }
    EXPECT_EQ(data, 0) << what;
  };
  PlotSpec p;
  for (int k = 0; k < 4; ++k) {
    Series s{"s" + std::to_string(k), std::nullopt, {}, {}};
    for (int i = 0; i <= 100; ++i) {
      s.xs.push_back(0.1 * i);
      s.ys.push_back(k + std::pow(0.1 * i, 2));  // rising to the top right
    }
    p.series.push_back(s);
  }
  check(p, "top right full");
  for (int k = 0; k < 4; ++k) {  // flat lines along the top and the bottom as well
    Series s{"", std::nullopt, {0.0, 10.0}, {k < 2 ? 0.0 + 0.2 * k : 100.0 + 0.5 * k, k < 2 ? 0.0 + 0.2 * k : 100.0 + 0.5 * k}};
    p.series.push_back(s);
  }
  for (double y = 0.0; y <= 104.0; y += 4.0) p.series.push_back({"", std::nullopt, {0.0, 0.3, 9.7, 10.0}, {y, y, y, y}});
  check(p, "all corners full");
}

TEST(Plot, MarkersAndPanelTags) {
  PlotSpec p;
  Series s{"rate", std::nullopt, {1, 2, 3, 4}, {0.0, 0.0, 0.0, 0.0}};
  s.markers = true;
  p.series.push_back(s);
  p.y_range = std::make_pair(-0.08, 1.08);
  const std::vector<PlotSpec> panels{p, p};
  const Scene fig = build_figure(panels, 2, 1000, 400);
  int markers = 0;
  for (const Layer& l : fig.layers)
    if (l.name == "plot.markers")
      for (const Item& it : l.items) markers += std::holds_alternative<Disc>(it) ? 1 : 0;
  EXPECT_EQ(markers, 8);
  std::vector<std::string> axes = texts_of(fig, "plot.axes");
  EXPECT_NE(std::find(axes.begin(), axes.end(), "(a)"), axes.end());
  EXPECT_NE(std::find(axes.begin(), axes.end(), "(b)"), axes.end());
  EXPECT_EQ(panel_tag(27), "(ab)");
  // A rate of 0 on a padded axis is drawn above the x axis, not on it.
  const Image img = plot_renderer().render(build_plot_scene(p, 600, 400));
  const Scene one = build_plot_scene(p, 600, 400);
  const View v = *one.layers[1].view;
  const double y0 = v.to_pixels({2.5, 0.0}).y(), axis = v.pixels.max.y();
  EXPECT_GT(axis - y0, 20.0);
  const Color c = img.at(static_cast<int>(v.to_pixels({2.5, 0.0}).x()), static_cast<int>(y0));
  EXPECT_LT(std::min({c.r, c.g, c.b}), 200);
}

// A band is one translucent polygon per finite run of points (hi forward, lo back), under the series, and it
// shades the pixels between its curves.
TEST(Plot, BandsAreTranslucentPolygonsBrokenAtNaN) {
  PlotSpec p;
  p.series.push_back(Series{"rate", Color{30, 90, 200, 255}, {0, 1, 2, 3, 4}, {0.5, 0.5, 0.5, 0.5, 0.5}});
  Band b;
  b.xs = {0, 1, 2, 3, 4};
  b.lo = {0.3, 0.3, std::nan(""), 0.3, 0.3};
  b.hi = {0.7, 0.7, 0.7, 0.7, 0.7};
  b.color = Color{30, 90, 200, 255};
  p.bands.push_back(b);
  p.y_range = std::make_pair(0.0, 1.0);
  const Scene s = build_plot_scene(p, 600, 400);
  std::vector<const Polygon*> polys;
  for (const Layer& l : s.layers)
    if (l.name == "plot.data")
      for (const Item& it : l.items)
        if (const auto* q = std::get_if<Polygon>(&it)) polys.push_back(q);
  ASSERT_EQ(polys.size(), 2u) << "broken at the NaN";
  EXPECT_EQ(polys[0]->points.size(), 4u);
  EXPECT_LT(polys[0]->fill.a, 255) << "translucent";
  const Image img = plot_renderer().render(s);
  const View v = *s.layers[1].view;
  const Vec2 inside = v.to_pixels({3.5, 0.4}), outside = v.to_pixels({3.5, 0.85});
  const Color ci = img.at(static_cast<int>(inside.x()), static_cast<int>(inside.y()));
  const Color co = img.at(static_cast<int>(outside.x()), static_cast<int>(outside.y()));
  EXPECT_LT(ci.r, co.r) << "shaded inside the band";
  EXPECT_GT(ci.r, 100) << "but not opaque";
}
