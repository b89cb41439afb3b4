#include <unistd.h>

#include <iostream>

#include "app/commands.hpp"
#include "app/visual_outputs.hpp"
#include "scenario/scenario_loader.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/seed.hpp"
#include "sim/interrupt.hpp"
#include "sim/run.hpp"
#include "sim/summary.hpp"

namespace flockbox {

std::pair<int, int> parse_size(const std::string& s) {
  const auto x = s.find('x');
  int w = 0, h = 0;
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    size_t a = 0, b = 0;
    w = std::stoi(s.substr(0, x), &a);
    h = std::stoi(s.substr(x + 1), &b);
    if (a != x || b != s.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("--size '" + s + "': expected WxH, e.g. 800x600");
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    throw std::invalid_argument("--size '" + s + "': width and height must be in [16, 8192]");
  return {w, h};
}

int run_command(const RunCommand& cmd) {
  // Frame options without --frames would be silently ignored: refuse them (bad input, exit 2).
  for (const auto& [given, name] : {std::pair{cmd.frame_every != 0, "--every"}, std::pair{!cmd.size.empty(), "--size"},
                                    std::pair{cmd.video, "--video"}})
    if (given && !cmd.frames) {
      std::cerr << "flockbox run: error: " << name << " needs --frames (it sets how frames are written)\n";
      return 2;
    }
  if (cmd.frame_every < 0) {
    std::cerr << "flockbox run: error: --every " << cmd.frame_every << ": must be >= 1 (steps between frames)\n";
    return 2;
  }
  std::optional<std::uint64_t> seed;
  if (cmd.seed) {
    seed = seed_from_text(*cmd.seed);
    if (!seed) {
      std::cerr << "flockbox run: error: --seed \"" << one_line(*cmd.seed) << "\": " << kSeedRule << "\n";
      return 2;
    }
  }
  nlohmann::json doc = read_scenario_json(cmd.scenario);
  RunOptions opt;
  opt.write_trace = !cmd.no_trace;
  opt.threads = cmd.threads;
  opt.progress = !cmd.quiet;
  opt.source_label = cmd.scenario;
  // Loaded (and validated) once, before touching the output folder: a bad scenario creates nothing.
  apply_overrides(doc, cmd.overrides);
  if (seed) doc["seed"] = *seed;
  if (cmd.steps) doc["steps"] = *cmd.steps;
  if (!cmd.trace_format.empty()) doc["trace_format"] = cmd.trace_format;
  const Scenario scenario = load_scenario(doc, cmd.scenario);
  opt.out_dir = cmd.out.empty() ? std::filesystem::path("renders") / scenario.name : std::filesystem::path(cmd.out);
  VisualOptions vis;
  vis.frames = cmd.frames;
  vis.frame_every = cmd.frame_every;
  try {
    vis.size = parse_size(cmd.size.empty() ? std::string("800x800") : cmd.size);
  } catch (const std::invalid_argument& e) {
    std::cerr << "flockbox run: error: " << e.what() << "\n";
    return 2;
  }
  vis.video = cmd.video;
  vis.plots = !cmd.no_plots;
  attach_visual_outputs(opt, vis);
  RunSummary summary;
  try {
    summary = run_scenario(scenario, opt);
  } catch (const Interrupted& e) {
    if (opt.progress && ::isatty(STDERR_FILENO) == 1) std::cerr << "\n";  // end the progress bar's line
    std::cerr << "flockbox run: " << e.what() << "\n";
    return e.exit_code();
  } catch (const RunFolderError& e) {
    std::cerr << "flockbox run: error: " << e.what() << "\n";
    return 2;
  }
  if (!cmd.quiet) std::cout << format_summary(summary) << "  run folder       " << opt.out_dir.string() << "\n";
  return 0;
}

}  // namespace flockbox
