// Render + PNG-encode one 1024x1024 frame (heat map, 1000 agents, ~3000 edges, 500-step trails),
// beside a bare clear + read-back of the same size, and the PNG encoder settings side by side.
// Targets (issue 12): render <= 10 ms CPU, encode <= 10 ms CPU. Last, the live frames of the default
// scenario beside the simulation steps between two frames (what `--frames` adds to a run; target <= 0.3x).
//
// CPU time, not wall time (the 2 cores are shared): encode is timed with CLOCK_THREAD_CPUTIME_ID
// (it runs on the calling thread); render with CLOCK_PROCESS_CPUTIME_ID, because llvmpipe rasterises
// on its own worker threads, whose CPU time a thread clock would miss. Every call in the steady-state
// window (after warm-up calls) is timed; medians are printed.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "render/frame.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"
#include "viz/frame_maker.hpp"

using namespace flockbox;
using namespace flockbox::render;

namespace {

double now_ms(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median over `reps` timed calls after `warm` untimed ones.
template <class F>
double cpu_ms(clockid_t clock, int warm, int reps, F&& f) {
  for (int i = 0; i < warm; ++i) f();
  std::vector<double> out;
  for (int i = 0; i < reps; ++i) {
    const double t0 = now_ms(clock);
    f();
    out.push_back(now_ms(clock) - t0);
  }
  return median(out);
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
    const int x = i % side;
    if (x + 1 < side && i + 1 < n) f.edges.push_back({i, i + 1, (i % 17) == 0});
    if (i + side < n) f.edges.push_back({i, i + side, false});
    if (x + 1 < side && i + side + 1 < n) f.edges.push_back({i, i + side + 1, false});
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

const char* filter_name(PngFilter f) {
  switch (f) {
    case PngFilter::kNone: return "none";
    case PngFilter::kSub: return "sub";
    case PngFilter::kUp: return "up";
    case PngFilter::kPaeth: return "paeth";
    case PngFilter::kAdaptive: return "adaptive";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  constexpr int kSize = 1024;
  const int warm = 2, reps = quick ? 5 : 15;
  Renderer r([] {
    RendererDef d = DefaultRendererDef();
    d.width = d.height = kSize;
    return d;
  }());
  std::printf("GL: %s\n", r.gl_info().c_str());
  const FrameData f = synthetic_frame();
  std::size_t trail_pts = 0;
  for (const auto& t : f.trails) trail_pts += t.size();
  std::printf("frame: %zu agents, %zu edges, %zu trail points, field %dx%d, %dx%d px\n", f.positions.size(),
              f.edges.size(), trail_pts, f.field->nx, f.field->ny, kSize, kSize);

  Scene bare;
  bare.width = bare.height = kSize;
  Scene scene;
  Image img;
  constexpr clockid_t kProc = CLOCK_PROCESS_CPUTIME_ID, kThread = CLOCK_THREAD_CPUTIME_ID;
  const double bare_ms = cpu_ms(kProc, warm, reps, [&] { img = r.render(bare); });
  const double build_ms = cpu_ms(kThread, warm, reps, [&] { scene = build_frame_scene(f, kSize, kSize); });
  const double render_ms = cpu_ms(kProc, warm, reps, [&] { img = r.render(scene); });
  const RenderStats st = r.last_stats();
  std::printf("last frame: %zu shapes, %zu triangles, %zu draw calls\n", st.shapes, st.triangles, st.draw_calls);
  std::printf("CPU ms (median of %d calls)   : bare clear+readback %.2f | build_frame_scene %.2f | render %.2f "
              "(target <= 10) | render/bare %.1fx\n",
              reps, bare_ms, build_ms, render_ms, render_ms / bare_ms);

  // The live frames of `flockbox run assets/scenarios/default.json --frames` (800 x 800, one frame every 15
  // steps): a frame's cost beside the 15 simulation steps it follows, i.e. what --frames adds to a run.
  {
    const Scenario sc = load_scenario(
        read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string()), "default.json");
    Simulation sim(sc);
    viz::FrameOptions fo;
    viz::read_render_options(sc, fo);
    viz::FrameMaker maker(sc, fo);
    Renderer live([] {
      RendererDef d = DefaultRendererDef();
      d.width = d.height = 800;
      return d;
    }());
    const int every = static_cast<int>(std::max<long>(1, sc.steps / 200));
    std::vector<double> sim_ms, render_live_ms, encode_live_ms;
    Image frame;
    int frames = 0;
    while (!sim.done() && frames < (quick ? 40 : 120)) {
      const double t0 = now_ms(kThread);
      for (int k = 0; k < every && !sim.done(); ++k) {
        sim.step();
        if (k + 1 < every) maker.push(viz::step_of(sim.data()));
      }
      const double t1 = now_ms(kThread);
      const viz::RecordedStep st = viz::step_of(sim.data());
      maker.push(st);
      const double p0 = now_ms(kProc);
      frame = maker.image(st, live);
      const double p1 = now_ms(kProc);
      const double e0 = now_ms(kThread);
      const auto png = encode_png(frame, maker.metadata(st));
      const double e1 = now_ms(kThread);
      if (++frames <= 3) continue;  // warm-up (JIT, atlas, heat map)
      sim_ms.push_back(t1 - t0);
      render_live_ms.push_back(p1 - p0);
      encode_live_ms.push_back(e1 - e0);
    }
    const double sm = median(sim_ms), rm = median(render_live_ms), em = median(encode_live_ms);
    std::printf("\ndefault.json live frames (800x800, %zu timed, one per %d steps), CPU ms median: %d steps %.2f | "
                "render %.2f | encode %.2f | (render + encode) / steps %.1fx (target <= 0.3x)\n",
                sim_ms.size(), every, every, sm, rm, em, (rm + em) / sm);
  }

  // Trails at their cap (FrameMaker::push, 1000 agents, trail_steps = 2000, every push timed after the trails
  // are full) beside the former trimming, push_back + erase(begin) per agent, on the same points.
  {
    const Scenario sc = load_scenario(bench_scene(1000, "off", 100), "trails");
    viz::FrameOptions fo;
    fo.trail_steps = 2000;
    viz::FrameMaker maker(sc, fo);
    std::vector<std::vector<Vec2>> old_trails(static_cast<std::size_t>(sc.n));
    viz::RecordedStep st;
    st.p.resize(static_cast<std::size_t>(sc.n));
    std::vector<double> t_new, t_old;
    for (int k = 0; k < fo.trail_steps + (quick ? 200 : 1000); ++k) {
      for (int i = 0; i < sc.n; ++i) st.p[static_cast<std::size_t>(i)] = Vec2(0.001 * k, i);
      const double a = now_ms(kThread);
      maker.push(st);
      const double b = now_ms(kThread);
      for (int i = 0; i < sc.n; ++i) {
        auto& t = old_trails[static_cast<std::size_t>(i)];
        t.push_back(st.p[static_cast<std::size_t>(i)]);
        if (static_cast<int>(t.size()) > fo.trail_steps) t.erase(t.begin());
      }
      const double c = now_ms(kThread);
      if (k < fo.trail_steps) continue;
      t_new.push_back(b - a);
      t_old.push_back(c - b);
    }
    const double mn = median(t_new), mo = median(t_old);
    std::printf("\ntrails at the cap (1000 agents x 2000 points), CPU ms per pushed step, median of %zu: FrameMaker::push "
                "%.4f | push_back + erase(begin) %.4f | %.1fx\n",
                t_new.size(), mn, mo, mo / mn);
  }

  // Encoder settings, all on the same rendered image, side by side. Lossless: each decodes to `img`.
  struct Row {
    PngDef def;
    const char* note;
  };
  const PngDef shipped = DefaultPngDef();
  using E = PngEncoder;
  using F = PngFilter;
  using S = PngStrategy;
  const std::vector<Row> rows = {
      {{E::kLibpng, 3, F::kPaeth, S::kDefault, false}, "before: libpng, zlib 3, Paeth, RGBA"},
      {{E::kLibpng, 3, F::kAdaptive, S::kDefault, false}, "libpng adaptive filters"},
      {{E::kLibpng, 1, F::kUp, S::kDefault, true}, ""},
      {{E::kLibpng, 1, F::kUp, S::kRle, true}, ""},
      {{E::kLibdeflate, 1, F::kNone, S::kDefault, true}, ""},
      {{E::kLibdeflate, 1, F::kUp, S::kDefault, true}, ""},
      {{E::kLibdeflate, 1, F::kPaeth, S::kDefault, true}, ""},
      {{E::kLibdeflate, 2, F::kUp, S::kDefault, true}, ""},
      {{E::kLibdeflate, 4, F::kUp, S::kDefault, true}, ""},
      {shipped, "shipped (DefaultPngDef)"},
  };
  std::printf("\n| encoder | level | filter | strategy | channels | encode CPU ms | bytes | time / before | size / before | note |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  double before_ms = 0;
  std::size_t before_bytes = 0;
  for (const Row& row : rows) {
    std::vector<std::uint8_t> png;
    const double ms = cpu_ms(kThread, 1, reps, [&] { png = encode_png(img, {{"bench", "render"}}, row.def); });
    if (before_bytes == 0) {
      before_ms = ms;
      before_bytes = png.size();
    }
    std::printf("| %s | %d | %s | %s | %s | %.2f | %zu | %.2f | %.2f | %s |\n",
                row.def.encoder == E::kLibdeflate ? "libdeflate" : "libpng", row.def.compression_level,
                filter_name(row.def.filter), row.def.strategy == S::kRle ? "rle" : "default",
                row.def.drop_opaque_alpha ? "RGB" : "RGBA", ms, png.size(), ms / before_ms,
                static_cast<double>(png.size()) / static_cast<double>(before_bytes), row.note);
  }
  return 0;
}
