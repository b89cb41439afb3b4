// Load + start and the memory of a run's outputs (issue 12), on bench_scene(n, "flockbox").
//   bench_io [--quick]   load_scenario (the seeded start generator and its checks) and the Simulation
//                        constructor (Box2D world, first graph), thread CPU, n = 1000 and 10 000.
//   bench_io --rss [N]   one run of N agents (default 10 000), 100 steps, trace and plots on, in this
//                        process: peak RSS after the simulation and after final.png + plots (target
//                        < 300 MB at n = 10 000).
// CPU time via CLOCK_THREAD_CPUTIME_ID (the 2 cores are shared); every call after one warm-up is timed.
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/visual_outputs.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/run.hpp"
#include "sim/simulation.hpp"

using namespace flockbox;

namespace {

double thread_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Peak resident set so far (VmHWM), MB.
double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

int load_and_start(bool quick) {
  std::printf("| n | load_scenario CPU s | Simulation() CPU s | load + start CPU s | target |\n| --- | --- | --- | --- | --- |\n");
  for (const int n : {1000, 10000}) {
    const nlohmann::json doc = bench_scene(n, "flockbox", 100);
    const int reps = quick ? 2 : 4;
    std::vector<double> load, start;
    for (int k = 0; k <= reps; ++k) {  // k = 0 warms up
      const double t0 = thread_s();
      const Scenario s = load_scenario(doc, "bench_scene");
      const double t1 = thread_s();
      { const Simulation sim(s); }
      const double t2 = thread_s();
      if (k == 0) continue;
      load.push_back(t1 - t0);
      start.push_back(t2 - t1);
    }
    std::printf("| %d | %.3f | %.3f | %.3f | %s |\n", n, median(load), median(start), median(load) + median(start),
                n == 10000 ? "< 1 s" : "");
  }
  return 0;
}

int rss(int n) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("flockbox_bench_io_" + std::to_string(::getpid()));
  RunOptions opt;
  opt.out_dir = out;
  opt.write_trace = true;
  VisualOptions vis;
  vis.plots = true;
  attach_visual_outputs(opt, vis);
  double before_outputs = 0;
  auto finished = opt.on_finished;
  opt.on_finished = [&](const fs::path& dir) {
    before_outputs = peak_rss_mb();
    finished(dir);
  };
  const double t0 = thread_s();
  run_scenario(bench_scene(n, "flockbox", 100), opt);
  const double cpu = thread_s() - t0;
  std::printf("n = %d, 100 steps, trace + final.png + plots: peak RSS %.0f MB after the simulation, %.0f MB at the end "
              "(target < 300 MB); main-thread CPU %.1f s\n",
              n, before_outputs, peak_rss_mb(), cpu);
  fs::remove_all(out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "--rss") return rss(args.size() > 1 ? std::atoi(args[1].c_str()) : 10000);
  return load_and_start(!args.empty() && args[0] == "--quick");
}
