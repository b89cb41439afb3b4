#include "app/cli.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <string>

#include "app/commands.hpp"
#include "app/eval_runner.hpp"
#include "scenario/memory_estimate.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {
namespace {

// Every subcommand's options; CLI11 writes into these while parsing, so they outlive the parse.
struct CliCommands {
  RunCommand run;
  RenderCommand render;
  ReproduceCommand repro;
  SweepCommand sweep;
  EvalOptions eval;
  std::string eval_out;
  bool eval_no_plots = false;
  ListCommand list;
  KeysCommand keys;
  CLI::App* run_cmd = nullptr;
  CLI::App* render_cmd = nullptr;
  CLI::App* repro_cmd = nullptr;
  CLI::App* sweep_cmd = nullptr;
  CLI::App* eval_cmd = nullptr;
  CLI::App* list_cmd = nullptr;
  CLI::App* keys_cmd = nullptr;
};

void add_run_and_render(CLI::App& app, CliCommands& c) {
  RunCommand& run = c.run;
  auto* run_cmd = c.run_cmd = app.add_subcommand("run", "simulate one scenario and write a run folder");
  run_cmd->add_option("scenario", run.scenario, "scenario JSON file (assets/scenarios/...)")->required();
  run_cmd->add_option("--out", run.out, "run folder (default renders/<scenario-name>)");
  run_cmd->add_option("--seed", run.seed, "override the scenario's seed");
  run_cmd->add_option("--steps", run.steps, "override the number of steps");
  run_cmd->add_option("--set", run.overrides, "override a key: --set safety.filter=paper (repeatable)");
  run_cmd->add_flag("--frames", run.frames, "write frames/frame_NNNNNN.png while simulating");
  run_cmd->add_option("--every", run.frame_every, "with --frames: a frame every K simulation steps (default ~200 frames)");
  run_cmd->add_option("--size", run.size, "with --frames: frame size WxH (default 800x800)");
  run_cmd->add_flag("--video", run.video, "with --frames: also encode movie.mp4 with ffmpeg if it is installed");
  run_cmd->add_flag("--no-trace", run.no_trace, "write no trace (trace/)");
  run_cmd->add_option("--trace-format", run.trace_format,
                      "csv: trace/agents.csv + edges.csv; hdf5: trace/trace.h5 (overrides the scenario's trace_format)")
      ->check(CLI::IsMember({"csv", "hdf5"}));
  run_cmd->add_option("--threads", run.threads, "per-agent stages on N threads (same trace for any N; default 1)")
      ->check(CLI::Range(1, 256));
  run_cmd->add_flag("--no-plots", run.no_plots, "skip final.png and plots/");
  run_cmd->add_flag("--quiet", run.quiet, "no progress and no summary");

  RenderCommand& render = c.render;
  auto* render_cmd = c.render_cmd = app.add_subcommand("render", "re-render frames and plots from a recorded run folder");
  render_cmd->add_option("run_dir", render.run_dir, "run folder written by `flockbox run`")->required();
  render_cmd->add_option("--every", render.frame_every, "a frame every K simulation steps, as in `run` (default ~200 frames)");
  render_cmd->add_option("--size", render.size, "frame size WxH");
  render_cmd->add_flag("--no-frames", render.no_frames, "plots and final.png only");
}

void add_reproduce_sweep_and_eval(CLI::App& app, CliCommands& c) {
  ReproduceCommand& repro = c.repro;
  auto* repro_cmd = c.repro_cmd = app.add_subcommand("reproduce", "run the paper's six scenarios and write the report");
  repro_cmd->add_option("--out", repro.out, "output folder (default renders/paper)");
  repro_cmd->add_option("--only", repro.only, "run only figures whose name contains this");

  SweepCommand& sweep = c.sweep;
  auto* sweep_cmd = c.sweep_cmd = app.add_subcommand("sweep", "run a parameter sweep (resumable; --jobs K; MPI-aware)");
  sweep_cmd->add_option("spec", sweep.spec, "sweep JSON (assets/sweeps/...) or, with --merge, the output folder");
  sweep_cmd->add_option("--out", sweep.out, "output folder (default renders/sweeps/<name>)");
  sweep_cmd->add_option("--jobs", sweep.jobs, "local parallel runs");
  sweep_cmd->add_option("--shard", sweep.shard, "run only shard i/N (Slurm job arrays)");
  sweep_cmd->add_flag("--merge", sweep.merge, "rebuild results.csv/aggregate.csv from <out>/runs");

  EvalOptions& eval = c.eval;
  auto* eval_cmd = c.eval_cmd = app.add_subcommand("eval", "score the mission on scenario families x seeds x filters (docs/mission.md)");
  eval_cmd->add_option("families", eval.families, "family JSON (assets/families/...) or, with --merge, the output folder");
  eval_cmd->add_option("--filters", eval.filters, "comma list of safety.filter names (default: the file's)");
  eval_cmd->add_option("--seeds", eval.seeds, "seeds, e.g. 1-50 or 1,4,9 (default: the file's)");
  eval_cmd->add_option("--jobs", eval.jobs, "local parallel runs");
  eval_cmd->add_option("--out", c.eval_out, "output folder (default renders/eval/<name>)");
  eval_cmd->add_option("--shard", eval.shard, "run only shard i/N (then --merge)");
  eval_cmd->add_option("--timeout", eval.timeout, "seconds per run before it is killed and recorded as failed");
  eval_cmd->add_flag("--merge", eval.merge, "rebuild the tables from <out>/runs");
  eval_cmd->add_flag("--no-plots", c.eval_no_plots, "skip plots/");
}

void add_list_and_keys(CLI::App& app, CliCommands& c) {
  c.list_cmd = app.add_subcommand("list", "list the shipped scenarios, paper figures, sweeps and families");
  c.list_cmd->add_option("--assets", c.list.assets, "assets folder (default ./assets, else the source tree's)");
  auto* keys_cmd = c.keys_cmd = app.add_subcommand("keys", "every scenario key with its type, default, unit, rule and meaning (the key tables)");
  keys_cmd->add_option("filter", c.keys.filter, "only keys containing this, e.g. safety");
  keys_cmd->add_flag("--markdown", c.keys.markdown, "print the Markdown table of docs/scenario-schema.md");
}

// Name what was typed: CLI11 alone answers an unknown subcommand with "Run with --help".
bool reject_unknown_subcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string sub = argv[1];
  bool known = false;
  std::string names;  // every subcommand, from the app itself (a new one is never left out)
  for (const auto* c : app.get_subcommands({})) {
    known = known || c->check_name(sub);
    names += (names.empty() ? "" : ", ") + c->get_name();
  }
  if (known) return false;
  std::cerr << "flockbox: error: unknown subcommand '" << sub << "': expected one of " << names
            << " (flockbox --help lists them)\n";
  return true;
}

// The exit code when parsing ends the program (--help, --version, a bad option), else nothing.
std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv) {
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
  return std::nullopt;
}

int eval_subcommand(CliCommands& c) {
  EvalOptions& eval = c.eval;
  // A given option is never silently dropped: an empty list or a negative timeout is an error.
  if (c.eval_cmd->count("--filters") > 0 && eval.filters.empty())
    throw ScenarioError("eval: key '--filters' = \"\": must be a non-empty comma list of safety.filter names");
  if (c.eval_cmd->count("--seeds") > 0 && eval.seeds.empty())
    throw ScenarioError("eval: key '--seeds' = \"\": must be a non-empty seed list (1-50 or 1,4,9)");
  if (c.eval_cmd->count("--timeout") > 0 && !(eval.timeout >= 0.0))
    throw ScenarioError("eval: key '--timeout' = " + c.eval_cmd->get_option("--timeout")->as<std::string>() +
                        ": must be a number >= 0 (s per run, 0 = none)");
  eval.out = c.eval_out;
  eval.plots = !c.eval_no_plots;
  return eval_main(eval);
}

// Runs the parsed subcommand; its errors become messages and exit codes (2: bad input, 1: failure).
int dispatch(CliCommands& c, int argc, char** argv) {
  try {
    if (*c.run_cmd) return run_command(c.run);
    if (*c.render_cmd) return render_command(c.render);
    if (*c.repro_cmd) return reproduce_command(c.repro);
    if (*c.sweep_cmd) return sweep_command(c.sweep, argc, argv);
    if (*c.eval_cmd) return eval_subcommand(c);
    if (*c.list_cmd) return list_command(c.list);
    if (*c.keys_cmd) return keys_command(c.keys);
  } catch (const ScenarioError& e) {
    std::cerr << "flockbox: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "flockbox: error: " << kOutOfMemory << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "flockbox: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"flockbox: collision-free source seeking and flocking with connectivity preservation (Box2D)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("flockbox ") + FLOCKBOX_VERSION);
  CliCommands commands;
  add_run_and_render(app, commands);
  add_reproduce_sweep_and_eval(app, commands);
  add_list_and_keys(app, commands);
  if (reject_unknown_subcommand(app, argc, argv)) return 2;
  if (const std::optional<int> code = parse_or_exit(app, argc, argv)) return *code;
  return dispatch(commands, argc, argv);
}

}  // namespace flockbox
