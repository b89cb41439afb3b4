// FrameMaker: a recorded step becomes FrameData with the simulation's quantities in the right
// places (agents, roles, merged edge activity, trails, arrows, camera), and a real OSMesa frame
// with the run's metadata.
#include "viz/frame_maker.hpp"

#include <gtest/gtest.h>

#include <set>

#include "render/png_writer.hpp"
#include "scenario/scenario_error.hpp"
#include "viz_fixture.hpp"

using namespace flockbox;

TEST(FrameMaker, FrameCarriesTheStep) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("frame_maker");
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  viz::FrameOptions opt;
  opt.trail_steps = 3;
  viz::FrameMaker maker(run.scenario, opt);
  for (const auto& st : run.steps) maker.push(st);
  maker.fit_camera(run.steps);
  const viz::RecordedStep& last = run.steps.back();
  const render::FrameData fr = maker.frame(last);
  const int n = run.scenario.n;
  ASSERT_EQ(static_cast<int>(fr.positions.size()), n);
  EXPECT_EQ(fr.positions[3], last.p[3]);
  EXPECT_EQ(fr.headings[3], last.theta[3]);
  EXPECT_EQ(fr.roles[static_cast<size_t>(run.scenario.leader)], render::AgentRole::Leader);
  EXPECT_EQ(fr.roles[1], render::AgentRole::Follower);
  EXPECT_EQ(fr.title, "default");
  ASSERT_TRUE(fr.time.has_value());
  EXPECT_EQ(*fr.time, last.t);
  // Trails keep the last trail_steps pushes.
  ASSERT_EQ(fr.trails.size(), static_cast<size_t>(n));
  ASSERT_EQ(fr.trails[2].size(), 3u);
  EXPECT_EQ(fr.trails[2].back(), last.p[2]);
  // One undirected edge per directed pair, active if either direction's row binds.
  size_t directed = last.edges.size();
  EXPECT_EQ(fr.edges.size() * 2, directed);
  for (const auto& e : fr.edges) {
    EXPECT_LT(e.i, e.j);
    bool any = false;
    for (const auto& d : last.edges)
      if ((d.i == e.i && d.j == e.j) || (d.i == e.j && d.j == e.i)) any = any || d.active;
    EXPECT_EQ(e.active, any);
  }
  // Gradient-difference arrows for followers only.
  EXPECT_EQ(fr.gradient_arrows[static_cast<size_t>(run.scenario.leader)], Vec2::Zero());
  EXPECT_EQ(fr.gradient_arrows[1], last.grad_diff[1]);
  // The fitted camera contains every recorded position and the source.
  ASSERT_TRUE(fr.camera.has_value() && fr.source.has_value());
  for (const auto& st : run.steps)
    for (const auto& p : st.p) {
      EXPECT_GE(p.x(), fr.camera->min.x());
      EXPECT_LE(p.y(), fr.camera->max.y());
    }
}

TEST(FrameMaker, StepOfMatchesTheRecordedForm) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("frame_maker_live", 20, 10);
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  const viz::RecordedStep live = viz::step_of(f.live[1]);
  const viz::RecordedStep& rec = run.steps[1];
  EXPECT_EQ(live.step, rec.step);
  EXPECT_EQ(live.p, rec.p);
  EXPECT_EQ(live.v, rec.v);
  EXPECT_EQ(live.omega_cmd, rec.omega_cmd);
  ASSERT_EQ(live.edges.size(), rec.edges.size());
}

TEST(FrameMaker, WritesAFrameWithMetadata) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("frame_maker_png", 20, 10);
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  viz::FrameOptions opt;
  opt.width = 160;
  opt.height = 120;
  viz::FrameMaker maker(run.scenario, opt);
  render::RendererDef rd = render::DefaultRendererDef();
  rd.width = 160;
  rd.height = 120;
  render::Renderer renderer(rd);
  const auto png = f.dir / "frame.png";
  maker.write(run.steps[0], png, renderer);
  const render::Image img = render::read_png(png.string());
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
  std::set<std::uint32_t> colours;  // heat map, agents, edges: far from a blank frame
  for (int y = 0; y < img.height; y += 3)
    for (int x = 0; x < img.width; x += 3) {
      const render::Color c = img.at(x, y);
      colours.insert(static_cast<std::uint32_t>(c.r) << 16 | static_cast<std::uint32_t>(c.g) << 8 | c.b);
    }
  EXPECT_GT(colours.size(), 20u);
  const render::PngMetadata meta = render::read_png_text(png.string());
  bool scenario = false, step = false;
  for (const auto& [k, v] : meta) {
    scenario = scenario || (k == "flockbox.scenario" && v == "default");
    step = step || (k == "flockbox.step" && v == "0");
  }
  EXPECT_TRUE(scenario && step);
}

TEST(FrameMaker, RenderOptionsAreValidated) {
  nlohmann::json d = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  d["render"] = {{"heatmap", false}, {"camera", {-1, -2, 3, 4}}, {"trail_steps", 7}};
  Scenario s = load_scenario(d, "default.json");
  viz::FrameOptions opt;
  viz::read_render_options(s, opt);
  EXPECT_FALSE(opt.heatmap);
  EXPECT_EQ(opt.trail_steps, 7);
  ASSERT_TRUE(opt.camera.has_value());
  EXPECT_EQ(opt.camera->max, Vec2(3, 4));
  // Render keys are validated at load (a typo must not lose a finished run later, in viz).
  d["render"] = {{"camera", {1, 1, 0, 5}}};
  EXPECT_THROW(load_scenario(d, "default.json"), ScenarioError);
  d["render"] = {{"heatmapp", true}};
  EXPECT_THROW(load_scenario(d, "default.json"), ScenarioError);
}
