#include "viz/frame_maker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "field/signal_field.hpp"
#include "scenario/field_factory.hpp"

namespace flockbox::viz {

void read_render_options(const Scenario& s, FrameOptions& opt) {
  const RenderSpec& r = s.render;  // validated by the loader
  opt.heatmap = r.heatmap;
  opt.contours = r.contours;
  opt.gradient_arrows = r.gradient_arrows;
  opt.gradient_scale = r.gradient_scale;
  opt.trail_steps = r.trail_steps;
  if (r.camera) opt.camera = render::Rect{r.camera_min, r.camera_max};
}

RecordedStep step_of(const SimData& d) {
  RecordedStep s;
  s.step = d.step;
  s.t = d.t;
  for (const AgentData& a : d.agents) {
    s.p.push_back(a.p);
    s.theta.push_back(a.theta);
    s.v.push_back(a.v);
    s.a_cmd.push_back(a.a_cmd);
    s.omega_cmd.push_back(a.omega_cmd);
    s.flock_err.push_back(a.flock_err);
    s.min_h.push_back(a.min_h);
    s.e_io.push_back(a.e_io);
    s.mu_io.push_back(a.mu_io);
    s.mu_i.push_back(a.mu_i);
    s.grad_diff.push_back(a.grad_diff);
    s.mu_tilde.push_back(a.mu_tilde);
  }
  for (const EdgeData& e : d.directed) s.edges.push_back({e.i, e.j, e.mu, e.d, e.h, e.gamma, e.active});
  return s;
}

FrameMaker::FrameMaker(const Scenario& scenario, FrameOptions options)
    : s_(scenario), opt_(std::move(options)), field_(make_field(scenario.field)) {
  trails_.resize(static_cast<size_t>(s_.n));
  trail_start_.assign(static_cast<size_t>(s_.n), 0);
  for (const auto& st : s_.initial) initial_.push_back(st.p);
  // Live frames cannot see the future: fit the start and the source with room to move.
  std::vector<Vec2> pts = initial_;
  pts.push_back(field_->source());
  Vec2 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
  const Vec2 c = 0.5 * (lo + hi);
  camera_ = render::Rect{c - Vec2(0.65 * span, 0.65 * span), c + Vec2(0.65 * span, 0.65 * span)};
  if (opt_.camera) camera_ = *opt_.camera;
}

FrameMaker::~FrameMaker() = default;

void FrameMaker::fit_camera(const std::vector<RecordedStep>& steps) {
  std::optional<std::pair<Vec2, Vec2>> box;
  for (const auto& st : steps)
    for (const auto& p : st.p) box = box ? std::pair{box->first.cwiseMin(p), box->second.cwiseMax(p)} : std::pair{p, p};
  fit_camera(box);
}

void FrameMaker::fit_camera(const std::optional<std::pair<Vec2, Vec2>>& positions) {
  if (opt_.camera) return;
  Vec2 lo = field_->source(), hi = lo;
  auto add = [&](const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  if (positions) {
    add(positions->first);
    add(positions->second);
  }
  for (const auto& o : s_.obstacles) {
    if (o.kind == ObstacleDef::Kind::kPolygon)
      for (const auto& v : o.vertices) add(v);
    else {
      const double r = o.kind == ObstacleDef::Kind::kCircle ? o.radius : o.half_extents.norm();
      add(o.center - Vec2(r, r));
      add(o.center + Vec2(r, r));
    }
  }
  // The data's bounding box with a margin (not squared: the frame keeps the aspect ratio and the
  // heat map fills whatever the canvas shows around it).
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 4 * s_.radius, 1e-3});
  const Vec2 pad = Vec2::Constant(0.04 * span + 2 * s_.radius);
  camera_ = render::Rect{lo - pad, hi + pad};
}

std::optional<render::FieldGrid> FrameMaker::sample_field(const render::Rect& rect) const {
  if (!opt_.heatmap) return std::nullopt;
  render::FieldGrid g;
  g.rect = rect;
  g.nx = g.ny = 160;
  g.values.resize(static_cast<size_t>(g.nx * g.ny));
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const Vec2 p(rect.min.x() + (x + 0.5) * rect.width() / g.nx, rect.min.y() + (y + 0.5) * rect.height() / g.ny);
      g.values[static_cast<size_t>(y * g.nx + x)] = static_cast<float>(field_->value(p));
    }
  return g;
}

const std::optional<render::FieldGrid>& FrameMaker::grid_for(const render::Rect& rect, std::optional<render::FieldGrid>& cache) const {
  if (!cache || !(cache->rect.min == rect.min && cache->rect.max == rect.max)) cache = sample_field(rect);
  return cache;
}

void FrameMaker::push(const RecordedStep& step) {
  for (size_t i = 0; i < trails_.size() && i < step.p.size(); ++i) {
    auto& t = trails_[i];
    std::size_t& start = trail_start_[i];
    t.push_back(step.p[i]);
    const std::size_t keep = static_cast<std::size_t>(std::max(opt_.trail_steps, 0));
    if (t.size() - start > keep) ++start;
    if (start > 0 && start >= std::max<std::size_t>(keep, 64)) {  // amortised O(1) per point
      t.erase(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(start));
      start = 0;
    }
  }
}

render::FrameData FrameMaker::frame(const RecordedStep& step, const std::string& title) const {
  render::FrameData f;
  const int n = s_.n;
  f.positions = step.p;
  f.radii.assign(static_cast<size_t>(n), s_.radius);
  f.headings = step.theta;
  f.roles.assign(static_cast<size_t>(n), render::AgentRole::Follower);
  f.roles[static_cast<size_t>(s_.leader)] = render::AgentRole::Leader;
  f.initial_positions = initial_;
  f.trails.resize(trails_.size());
  for (size_t i = 0; i < trails_.size(); ++i)
    f.trails[i].assign(trails_[i].begin() + static_cast<std::ptrdiff_t>(trail_start_[i]), trails_[i].end());
  // Either direction's QP may bind: an undirected edge (i < j) is active if i's or j's view of it is.
  // The reverse views (i > j) are sorted by (j, i) once, so each lookup is a binary search (E log E).
  struct Reverse {
    int lo, hi;
    bool active;
  };
  std::vector<Reverse> reverse;
  for (const auto& e : step.edges)
    if (e.i > e.j) reverse.push_back({e.j, e.i, e.active});
  const auto before = [](const Reverse& a, const Reverse& b) { return a.lo != b.lo ? a.lo < b.lo : a.hi < b.hi; };
  std::sort(reverse.begin(), reverse.end(), before);
  f.edges.reserve(step.edges.size() - reverse.size());
  for (const auto& e : step.edges) {
    if (e.i > e.j) continue;
    bool active = e.active;
    const auto [lo, hi] = std::equal_range(reverse.begin(), reverse.end(), Reverse{e.i, e.j, false}, before);
    for (auto it = lo; it != hi; ++it) active = active || it->active;
    f.edges.push_back({e.i, e.j, active});
  }
  if (opt_.gradient_arrows) {
    f.gradient_arrows = step.grad_diff;
    f.gradient_arrows[static_cast<size_t>(s_.leader)] = Vec2::Zero();
  }
  for (const auto& o : s_.obstacles) {
    if (o.kind == ObstacleDef::Kind::kCircle) {
      f.obstacle_circles.push_back({o.center, o.radius});
    } else if (o.kind == ObstacleDef::Kind::kBox) {
      const double c = std::cos(o.angle), sn = std::sin(o.angle);
      std::vector<Vec2> poly;
      for (const Vec2& q : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)}) {
        const Vec2 l(q.x() * o.half_extents.x(), q.y() * o.half_extents.y());
        poly.push_back(o.center + Vec2(c * l.x() - sn * l.y(), sn * l.x() + c * l.y()));
      }
      f.obstacle_polygons.push_back(poly);
    } else {
      f.obstacle_polygons.push_back(o.vertices);
    }
  }
  if (s_.arena.enabled) {
    const auto& a = s_.arena;
    const double w = a.wall_thickness;
    auto box = [&](double x0, double y0, double x1, double y1) {
      f.obstacle_polygons.push_back({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)});
    };
    box(a.xmin - w, a.ymin - w, a.xmin, a.ymax + w);
    box(a.xmax, a.ymin - w, a.xmax + w, a.ymax + w);
    box(a.xmin, a.ymin - w, a.xmax, a.ymin);
    box(a.xmin, a.ymax, a.xmax, a.ymax + w);
  }
  f.source = field_->source();
  f.field = grid_for(camera_, camera_grid_);  // image() resamples it over the fitted view
  f.time = step.t;
  f.title = title.empty() ? s_.name : title;
  f.camera = camera_;
  return f;
}

render::PngMetadata FrameMaker::metadata(const RecordedStep& step) const {
  char t[32];
  std::snprintf(t, sizeof t, "%.4f", step.t);
  return {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION},
          {"flockbox.scenario", s_.name},
          {"flockbox.seed", std::to_string(s_.seed)},
          {"flockbox.step", std::to_string(step.step)},
          {"flockbox.t", t}};
}

render::Image FrameMaker::image(const RecordedStep& step, render::Renderer& renderer, const std::string& title,
                                int width, int height) const {
  render::FrameStyle style = render::DefaultFrameStyle();
  style.show_heatmap = opt_.heatmap;
  style.show_contours = opt_.heatmap && opt_.contours;
  style.default_radius = s_.radius;
  double longest = 0;
  for (const auto& g : step.grad_diff) longest = std::max(longest, g.norm());
  style.gradient_scale = opt_.gradient_scale > 0 ? opt_.gradient_scale
                                                  : (longest > 0 ? 0.08 * camera_.width() / longest : 1.0);
  const int w = width > 0 ? width : opt_.width, h = height > 0 ? height : opt_.height;
  render::FrameData f = frame(step, title);
  f.legend_hint = legend_hint_;  // a video's overlays stay put while they cover no data
  f.scale_bar_hint = scale_bar_hint_;
  const render::FrameLayout layout = render::layout_frame(f, w, h, style);
  if (layout.legend) legend_hint_ = layout.legend->min;
  if (layout.scale_bar) scale_bar_hint_ = layout.scale_bar->min;
  // The heat map covers exactly what the canvas shows (the fitted view), sampled once per view.
  f.field = grid_for(layout.view.world, view_grid_);
  return renderer.render(render::build_frame_scene(f, layout, w, h, style));  // the field does not move the layout
}

void FrameMaker::write(const RecordedStep& step, const std::filesystem::path& path, render::Renderer& renderer,
                       const std::string& title) const {
  render::write_png(path.string(), image(step, renderer, title), metadata(step));
}

}  // namespace flockbox::viz
