// FrameMaker: the camera is the run's bounding box and the heat map fills the whole data area.
#include <gtest/gtest.h>

#include "render/png_writer.hpp"
#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"
#include "viz/frame_maker.hpp"

using namespace flockbox;

TEST(FrameMaker, HeatMapFillsTheCanvasAroundAWideRun) {
  nlohmann::json doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  doc["agents"]["count"] = 2;
  doc["agents"].erase("random");
  doc["agents"]["initial"] = {{4.0, 1.0, 0.0}, {4.0, 1.6, 0.0}};
  const Scenario s = load_scenario(doc, "wide");
  // A wide, flat run: x from 0 (the source) to 4 m, y within 1 m.
  std::vector<viz::RecordedStep> steps;
  for (int k = 0; k < 3; ++k) {
    viz::RecordedStep st;
    st.step = k;
    st.t = 0.01 * k;
    for (int i = 0; i < 2; ++i) {
      st.p.emplace_back(4.0 - 1.5 * k, 1.0 + 0.6 * i);
      st.theta.push_back(3.14);
      st.grad_diff.emplace_back(0.0, 0.0);
    }
    steps.push_back(st);
  }
  viz::FrameOptions fo;
  fo.width = 400;
  fo.height = 400;
  viz::FrameMaker maker(s, fo);
  maker.fit_camera(steps);
  for (const auto& st : steps) maker.push(st);
  const auto dir = fbtest::scratch_dir("frame_maker");
  render::Renderer r;
  maker.write(steps.back(), dir / "f.png", r);
  const render::Image img = render::read_png((dir / "f.png").string());
  // Above and below the flat run (outside its bounding box) the field is still drawn.
  for (const int y : {60, 200, 330}) {
    const render::Color c = img.at(200, y);
    EXPECT_FALSE(c.r > 245 && c.g > 245 && c.b > 245) << "white at y = " << y;
  }
  std::string t;
  for (const auto& [k, v] : render::read_png_text((dir / "f.png").string()))
    if (k == "flockbox.t") t = v;
  EXPECT_EQ(t, "0.0200");
  std::filesystem::remove_all(dir);
}
