// Render + PNG-encode one 1024x1024 frame (heat map, 1000 agents, ~3000 edges, 500-step trails),
// beside a bare clear + read-back of the same size. Targets: render <= 30 ms, frame <= 5x bare.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "render/frame.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"

using namespace flockbox;
using namespace flockbox::render;

namespace {

double median_ms(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
std::vector<double> time_ms(int reps, F&& f) {
  std::vector<double> out;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    out.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return out;
}

FrameData synthetic_frame() {
  std::mt19937_64 rng(7);
  auto u = [&] { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); };
  FrameData f;
  const int side = 32, n = 1000, steps = 500;
  const double spacing = 3.0;
  for (int i = 0; i < n; ++i) {
    const Vec2 p((i % side) * spacing + u(), (i / side) * spacing + u());
    const double th = 2 * 3.14159265 * u();
    f.positions.push_back(p);
    f.headings.push_back(th);
    f.roles.push_back(i == 0 ? AgentRole::Leader : AgentRole::Follower);
    f.initial_positions.push_back(p - Vec2(10.0, 6.0));
    std::vector<Vec2> t;
    t.reserve(steps);
    for (int k = 0; k < steps; ++k) {
      const double s = static_cast<double>(k) / (steps - 1);
      t.push_back(f.initial_positions.back() * (1 - s) + p * s + Vec2(0.8 * std::sin(12.0 * s + th), 0.8 * std::cos(9.0 * s)));
    }
    f.trails.push_back(std::move(t));
  }
  for (int i = 0; i < n; ++i) {
    const int x = i % side, y = i / side;
    if (x + 1 < side && i + 1 < n) f.edges.push_back({i, i + 1, (i % 17) == 0});
    if (i + side < n) f.edges.push_back({i, i + side, false});
    if (x + 1 < side && i + side + 1 < n) f.edges.push_back({i, i + side + 1, false});
    (void)y;
  }
  FieldGrid g;
  g.rect = {{-15.0, -10.0}, {100.0, 100.0}};
  g.nx = g.ny = 256;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.rect.min.x() + (i + 0.5) * g.rect.width() / g.nx - 60.0;
      const double y = g.rect.min.y() + (j + 0.5) * g.rect.height() / g.ny - 50.0;
      g.values.push_back(static_cast<float>(std::log(std::cosh(0.05 * x)) + std::log(std::cosh(0.08 * y))));
    }
  f.field = g;
  f.source = Vec2(60.0, 50.0);
  f.radii = {0.25};
  f.time = 25.0;
  return f;
}

}  // namespace

int main() {
  constexpr int kSize = 1024, kReps = 9;
  Renderer r([] {
    RendererDef d = DefaultRendererDef();
    d.width = d.height = kSize;
    return d;
  }());
  std::printf("GL: %s\n", r.gl_info().c_str());
  const FrameData f = synthetic_frame();
  std::size_t trail_pts = 0;
  for (const auto& t : f.trails) trail_pts += t.size();
  std::printf("frame: %zu agents, %zu edges, %zu trail points, field %dx%d\n", f.positions.size(), f.edges.size(), trail_pts,
              f.field->nx, f.field->ny);

  Scene bare;
  bare.width = bare.height = kSize;
  Scene scene;
  Image img;
  r.render(bare);  // warm up (JIT, atlas)
  r.render(build_frame_scene(f, kSize, kSize));

  const double bare_ms = median_ms(time_ms(kReps, [&] { img = r.render(bare); }));
  const double build_ms = median_ms(time_ms(kReps, [&] { scene = build_frame_scene(f, kSize, kSize); }));
  const double render_ms = median_ms(time_ms(kReps, [&] { img = r.render(scene); }));
  std::vector<std::uint8_t> png;
  const RenderStats st_frame = r.last_stats();
  const double encode_ms = median_ms(time_ms(kReps, [&] { png = encode_png(img, {{"bench", "render"}}); }));

  const RenderStats& st = st_frame;
  std::printf("last frame: %zu shapes, %zu triangles, %zu draw calls; CPU build %.2f ms, GL %.2f ms\n", st.shapes,
              st.triangles, st.draw_calls, st.build_ms, st.gl_ms);
  std::printf("bare clear+readback : %8.2f ms\n", bare_ms);
  std::printf("build_frame_scene   : %8.2f ms\n", build_ms);
  std::printf("render (GL+readback): %8.2f ms  (target <= 30 ms)\n", render_ms);
  std::printf("PNG encode          : %8.2f ms  (%zu bytes)\n", encode_ms, png.size());
  std::printf("render / bare       : %8.2f x   (target <= 5 x)\n", render_ms / bare_ms);
  std::printf("(build + render + encode) / bare: %.2f x\n", (build_ms + render_ms + encode_ms) / bare_ms);
  return 0;
}
