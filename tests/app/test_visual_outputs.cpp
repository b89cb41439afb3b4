// Visual outputs of a run: live frames every K steps (and the last), final.png and plots/ once the
// run folder is final, and `flockbox render` re-rendering the same folder from its trace.
#include "app/visual_outputs.hpp"

#include <gtest/gtest.h>

#include <csignal>

#include "render/png_writer.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/interrupt.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {
nlohmann::json short_default() {
  nlohmann::json d = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  d["steps"] = 30;
  d["record_every"] = 5;
  return d;
}
int count_pngs(const fs::path& dir) {
  int n = 0;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
  return n;
}
}  // namespace

TEST(VisualOutputs, LiveFramesFinalImageAndPlots) {
  const fs::path out = fbtest::scratch_dir("visual_outputs") / "run";
  RunOptions o;
  o.out_dir = out;
  VisualOptions v;
  v.frames = true;
  v.frame_every = 10;
  v.size = {96, 96};
  attach_visual_outputs(o, v);
  run_scenario(short_default(), o);
  EXPECT_EQ(count_pngs(out / "frames"), 4);  // steps 0, 10, 20 and the last, 29
  const render::Image fin = render::read_png((out / "final.png").string());
  EXPECT_EQ(fin.width, 800);  // final.png is always 800 x 800
  EXPECT_GE(count_pngs(out / "plots"), 5);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

TEST(VisualOutputs, RenderFolderRedrawsFromTheTrace) {
  const fs::path out = fbtest::scratch_dir("visual_outputs_render") / "run";
  RunOptions o;
  o.out_dir = out;
  run_scenario(short_default(), o);  // trace only
  EXPECT_FALSE(fs::exists(out / "final.png"));
  RenderFolderOptions r;
  r.frame_every = 10;  // steps
  r.size = {64, 48};
  r.plots = false;
  render_run_folder(out, r);
  EXPECT_EQ(count_pngs(out / "frames"), 4);  // rows at steps 0, 5, …, 25, 29: frames at 0, 10, 20 and the last
  const render::Image fin = render::read_png((out / "final.png").string());
  EXPECT_EQ(fin.width, 64);
  EXPECT_EQ(fin.height, 48);
  EXPECT_FALSE(fs::exists(out / "plots"));
}

// Issue 34 item 7: SIGINT during `render` stops it between frames with Interrupted (the command prints one
// line and exits 130), and the folder is as it was: the previous frames/ is put back, final.png untouched.
TEST(VisualOutputs, AnInterruptedRenderLeavesTheFolderAsItWas) {
  const fs::path out = fbtest::scratch_dir("visual_outputs_interrupt") / "run";
  RunOptions o;
  o.out_dir = out;
  run_scenario(short_default(), o);
  RenderFolderOptions r;
  r.frame_every = 10;
  r.size = {64, 48};
  r.plots = false;
  render_run_folder(out, r);  // a complete earlier render: 4 frames
  const auto final_before = fs::last_write_time(out / "final.png");
  r.frame_every = 5;  // would make 7 frames
  {
    const InterruptGuard guard;
    std::raise(SIGINT);  // recorded by the guard's handler, seen at the first step boundary
    try {
      render_run_folder(out, r);
      FAIL() << "not interrupted";
    } catch (const Interrupted& e) {
      EXPECT_EQ(e.exit_code(), 130);
      EXPECT_NE(std::string(e.what()).find("interrupted by SIGINT"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(count_pngs(out / "frames"), 4) << "the earlier frames are back";
  EXPECT_EQ(fs::last_write_time(out / "final.png"), final_before);
  // A first render interrupted after some frames leaves no frames/ behind.
  fs::remove_all(out / "frames");
  r.frame_every = 1;
  {
    const InterruptGuard guard;
    std::raise(SIGINT);
    EXPECT_THROW(render_run_folder(out, r), Interrupted);
  }
  EXPECT_FALSE(fs::exists(out / "frames"));
}
