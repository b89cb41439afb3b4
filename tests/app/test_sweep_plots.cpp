// write_sweep_plots: a finished sweep with a numeric axis gets its two rate panels (real PNGs); a
// sweep whose axes are not numeric, or a folder that is not a sweep, gets none.
#include "app/sweep_plots.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include "app/sweep_runner.hpp"
#include "render/png_writer.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {
nlohmann::ordered_json sweep(const char* axes) {
  nlohmann::ordered_json d = nlohmann::ordered_json::parse(R"({
    "name": "plots",
    "base": {
      "name": "plots", "seed": 1, "dt": 0.01, "steps": 50,
      "field": {"type": "quadratic", "H": [[1, 0], [0, 1]], "center": [0, 0]},
      "agents": {"count": 3, "radius": 0.05, "random": {"region": [2, 2, 4, 4], "min_gap": 0.2}},
      "followers": {"law": "orientation_based", "d_star": 1.0},
      "graph": {"type": "dynamic", "r": 10},
      "safety": {"filter": "off", "d_r": 0.5}
    },
    "seeds": {"count": 2, "start": 1}
  })");
  d["axes"] = nlohmann::ordered_json::parse(axes);
  return d;
}

fs::path run(const nlohmann::ordered_json& doc, const std::string& tag) {
  const fs::path out = fs::temp_directory_path() / ("flockbox_sweep_plots_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(out);
  SweepOptions o;
  o.out = out;
  o.jobs = 1;
  o.progress = false;
  o.use_mpi = false;
  const SweepReport r = run_sweep(parse_sweep_spec(doc, "plots.json"), o);
  EXPECT_EQ(r.failed, 0);
  return out;
}
}  // namespace

TEST(SweepPlots, NumericAxisGivesBothRatePanels) {
  const fs::path out = run(sweep(R"({"followers.d_star": [1.0, 1.5]})"), "numeric");
  const std::vector<std::string> names = write_sweep_plots(out);
  const std::vector<std::string> want = {"success_rate.png", "collision_rate.png"};
  EXPECT_EQ(names, want);
  for (const auto& n : names) {
    const render::Image img = render::read_png((out / "plots" / n).string());
    EXPECT_GT(img.width, 100) << n;
    EXPECT_GT(img.height, 100) << n;
  }
  fs::remove_all(out);
}

TEST(SweepPlots, NoNumericAxisOrNoSweepGivesNothing) {
  const fs::path out = run(sweep(R"({"safety.filter": ["off", "paper"]})"), "choice");
  EXPECT_TRUE(write_sweep_plots(out).empty());
  EXPECT_FALSE(fs::exists(out / "plots" / "success_rate.png"));
  fs::remove_all(out);
  EXPECT_TRUE(write_sweep_plots(fs::temp_directory_path() / "flockbox_no_such_sweep").empty());
}
