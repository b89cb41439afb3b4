#include "app/cli.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {

int run_cli(int argc, char** argv) {
  CLI::App app{"flockbox: collision-free source seeking and flocking with connectivity preservation (Box2D)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("flockbox ") + FLOCKBOX_VERSION);

  RunCommand run;
  auto* run_cmd = app.add_subcommand("run", "simulate one scenario and write a run folder");
  run_cmd->add_option("scenario", run.scenario, "scenario JSON file (assets/scenarios/...)")->required();
  run_cmd->add_option("--out", run.out, "run folder (default renders/<scenario-name>)");
  run_cmd->add_option("--seed", run.seed, "override the scenario's seed");
  run_cmd->add_option("--steps", run.steps, "override the number of steps");
  run_cmd->add_option("--set", run.overrides, "override a key: --set safety.filter=paper (repeatable)");
  run_cmd->add_flag("--frames", run.frames, "write frames/frame_NNNNNN.png while simulating");
  run_cmd->add_option("--every", run.frame_every, "frame interval in steps (default: ~200 frames per run)");
  run_cmd->add_option("--size", run.size, "frame size WxH (default 800x800)");
  run_cmd->add_flag("--video", run.video, "also encode movie.mp4 with ffmpeg if it is installed");
  run_cmd->add_flag("--no-trace", run.no_trace, "skip trace/*.csv");
  run_cmd->add_flag("--no-plots", run.no_plots, "skip final.png and plots/");
  run_cmd->add_flag("--quiet", run.quiet, "no progress and no summary");

  RenderCommand render;
  auto* render_cmd = app.add_subcommand("render", "re-render frames and plots from a recorded run folder");
  render_cmd->add_option("run_dir", render.run_dir, "run folder written by `flockbox run`")->required();
  render_cmd->add_option("--every", render.frame_every, "frame interval in recorded rows");
  render_cmd->add_option("--size", render.size, "frame size WxH");
  render_cmd->add_flag("--no-frames", render.no_frames, "plots and final.png only");

  ReproduceCommand repro;
  auto* repro_cmd = app.add_subcommand("reproduce", "run the paper's six scenarios and write the report");
  repro_cmd->add_option("--out", repro.out, "output folder (default renders/paper)");
  repro_cmd->add_option("--only", repro.only, "run only figures whose name contains this");

  SweepCommand sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "run a parameter sweep (resumable; --jobs K; MPI-aware)");
  sweep_cmd->add_option("spec", sweep.spec, "sweep JSON (assets/sweeps/...) or, with --merge, the output folder");
  sweep_cmd->add_option("--out", sweep.out, "output folder (default renders/sweeps/<name>)");
  sweep_cmd->add_option("--jobs", sweep.jobs, "local parallel runs");
  sweep_cmd->add_option("--shard", sweep.shard, "run only shard i/N (Slurm job arrays)");
  sweep_cmd->add_flag("--merge", sweep.merge, "rebuild results.csv/aggregate.csv from <out>/runs");


  // Name what was typed: CLI11 alone answers an unknown subcommand with "Run with --help".
  if (argc >= 2 && argv[1][0] != '-') {
    const std::string sub = argv[1];
    bool known = false;
    for (const auto* c : app.get_subcommands({})) known = known || c->check_name(sub);
    if (!known) {
      std::cerr << "flockbox: error: unknown subcommand '" << sub
                << "': expected one of run, render, reproduce, sweep (flockbox --help lists them)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::cerr << "flockbox: error: " << what << " (flockbox --help lists the options)\n";
    return 2;
  }
  try {
    if (*run_cmd) return run_command(run);
    if (*render_cmd) return render_command(render);
    if (*repro_cmd) return reproduce_command(repro);
    if (*sweep_cmd) return sweep_command(sweep, argc, argv);
  } catch (const ScenarioError& e) {
    std::cerr << "flockbox: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flockbox: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace flockbox
