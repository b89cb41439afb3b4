#include "sim/run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/staged_folder.hpp"
#include "scenario/reachability.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/interrupt.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/reference_run.hpp"
#include "sim/simulation.hpp"
#include "sim/summary.hpp"
#include "sim/trace_recorder.hpp"

namespace flockbox {
namespace {

std::string format_duration(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

// Progress on stderr: a bar on a terminal, a line every ~10 % (at most every 2 s) elsewhere.
class Progress {
 public:
  Progress(bool enabled, long total, std::string label)
      : enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1), total_(total), label_(std::move(label)),
        start_(std::chrono::steady_clock::now()), last_(start_) {}
  void update(long done) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    const bool final = done == total_;
    const int pct = static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total_));
    if (tty_) {
      if (since < 0.1 && !final) return;
    } else if (!final && (pct / 10 == last_pct_ / 10 || since < 2.0)) {
      return;
    }
    last_ = now;
    last_pct_ = pct;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    char line[256];
    if (tty_) {
      const int width = 30, fill = pct * width / 100;
      std::string bar(static_cast<size_t>(fill), '#');
      bar += std::string(static_cast<size_t>(width - fill), '-');
      std::snprintf(line, sizeof line, "\r%s [%s] %3d%% %ld/%ld steps  %.0f steps/s  ETA %s   ", label_.c_str(),
                    bar.c_str(), pct, done, total_, rate, format_duration(eta).c_str());
      std::cerr << line << (final ? "\n" : "") << std::flush;
    } else {
      std::snprintf(line, sizeof line, "%s: %d%% (%ld/%ld steps, %.0f steps/s, ETA %s)\n", label_.c_str(), pct, done,
                    total_, rate, format_duration(eta).c_str());
      std::cerr << line << std::flush;
    }
  }

 private:
  bool enabled_, tty_;
  long total_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_;
  int last_pct_ = -1;
};

}  // namespace

bool is_finished_run_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / "summary.json", ec);
}

std::string recover_run_folder(const std::filesystem::path& dir) {
  return recover_staged_folder(dir, [](const std::filesystem::path& p) { return is_finished_run_folder(p); });
}

namespace {

// A link as --out is refused before anything runs: the swap renames the link, not the folder it
// points to, so such a run could never be replaced (and a link loop could never be written).
void check_not_a_link(const std::filesystem::path& given) {
  namespace fs = std::filesystem;
  const fs::path out = normalized_folder(given);  // "link/" names the link too
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(out, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw RunFolderError("run folder '" + given.string() + "': " + ec.message() + ": choose another --out");
  if (!fs::is_symlink(st)) return;
  const fs::path target = fs::read_symlink(out, ec);
  (void)fs::status(out, ec);  // only for ec: ELOOP marks a loop
  throw RunFolderError("run folder '" + given.string() + "' is a symbolic link" +
                       (ec == std::errc::too_many_symbolic_link_levels ? std::string(" loop") : "") + " (to '" +
                       target.string() + "'): a run replaces its folder, so give the folder itself as --out");
}

// One folder rule (docs/outputs.md): only a folder this program made is replaced, and only its own files.
// A folder is ours when it is empty or holds summary.json (written last: the mark of a finished run); it is
// replaced only when every entry in it is one a run or a render writes, of the kind it writes (a regular file
// named `frames` is a user's, not our folder of frames), or a temporary of one, so a user's file beside
// them is never deleted by the swap.
bool is_run_output_entry(const std::filesystem::directory_entry& e) {
  namespace fs = std::filesystem;
  const std::string n = e.path().filename().string();
  std::error_code ec;
  const fs::file_status st = e.symlink_status(ec);
  if (ec || fs::is_symlink(st)) return false;  // a planted link is the user's, whatever its name
  static const char* const kFiles[] = {"scenario.resolved.json", "summary.json", "final.png", "movie.mp4"};
  static const char* const kFolders[] = {"trace", "frames", "plots"};
  for (const char* k : kFiles)
    if (n == k) return fs::is_regular_file(st);
  for (const char* k : kFolders)
    if (n == k) return fs::is_directory(st);
  // Temporaries of a killed run or render: <file>.tmp-<hex>, .movie-XXXXXX, .frames.old-<pid>-XXXXXX.
  return n.find(".tmp-") != std::string::npos || n.rfind(".movie-", 0) == 0 || n.rfind(".frames.", 0) == 0;
}

}  // namespace

void check_run_folder_replaceable(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec))
    throw RunFolderError("run folder '" + out.string() + "' is a file, not a folder: choose another --out");
  if (fs::is_empty(out, ec)) return;
  if (!is_finished_run_folder(out))
    throw RunFolderError("run folder '" + out.string() +
                         "' is not empty and holds no flockbox run (no summary.json): a run replaces only a folder "
                         "it made, so choose another --out or empty it");
  for (const auto& e : fs::directory_iterator(out, ec))
    if (!is_run_output_entry(e))
      throw RunFolderError("run folder '" + out.string() + "' holds '" + e.path().filename().string() +
                           "', which flockbox did not write: a re-run replaces the whole folder, so move it out "
                           "or choose another --out");
}

namespace {

void check_interrupt(const Scenario& s, long done, const std::filesystem::path& out) {
  if (const int sig = interrupt_signal()) {
    char at[96];
    std::snprintf(at, sizeof at, " at step %ld of %ld (t = %.2f s)", done, static_cast<long>(s.steps),
                  static_cast<double>(done) * s.dt);
    throw Interrupted(sig, "interrupted by " + signal_name(sig) + at + "; temporary files removed, " + out.string() +
                               " left as it was");
  }
}

}  // namespace

RunSummary run_scenario(const nlohmann::json& scenario_doc, const RunOptions& options) {
  nlohmann::json doc = scenario_doc;
  apply_overrides(doc, options.overrides);
  if (options.seed) doc["seed"] = *options.seed;
  if (options.steps) doc["steps"] = *options.steps;
  const std::string label = options.source_label.empty() ? std::string("<scenario>") : options.source_label;
  return run_scenario(load_scenario(doc, label), options);
}

namespace {

// What the main simulation leaves for the judge: its Simulation is gone by then (outputs read the trace).
struct MainRun {
  std::unique_ptr<Simulation> sim;
  std::uint64_t trace_hash = 0;
};

// The main simulation: every step recorded to the trace, shown to the observer and the progress line.
MainRun simulate_main(const Scenario& scenario, const RunOptions& options, const std::filesystem::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  MainRun run{std::make_unique<Simulation>(scenario)};
  Simulation& sim = *run.sim;
  sim.set_threads(options.threads);
  // The trace rows' rule below; an observer (frames, figures) may read any step's terms.
  sim.set_trace_terms_every(options.observer ? 1 : options.write_trace ? scenario.record_every : 0);
  std::unique_ptr<TraceRecorder> rec;
  if (options.write_trace) rec = std::make_unique<TraceRecorder>(out, scenario.leader, scenario.trace_format);
  if (options.on_started) options.on_started(out);
  Progress progress(options.progress, scenario.steps, scenario.name);
  while (!sim.done()) {
    check_interrupt(scenario, sim.steps_done(), options.out_dir);
    sim.step();
    const bool last = sim.done();
    if (rec && (sim.data().step % scenario.record_every == 0 || last)) rec->record(sim.data());
    if (options.observer) options.observer(sim, last);
    progress.update(sim.steps_done());
  }
  run.trace_hash = rec ? rec->finish() : 0;
  sim.mutable_stats().wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

// Frames/plots, read back from the finished trace.
void write_outputs(const Scenario& scenario, const RunOptions& options, const std::filesystem::path& out) {
  if (!options.on_finished) return;
  const auto f0 = std::chrono::steady_clock::now();
  const bool say = options.progress && !options.finishing_label.empty();  // nothing to write, nothing to say
  if (say) std::cerr << scenario.name << ": writing " << options.finishing_label << " ..." << std::flush;
  options.on_finished(out);
  if (say) {
    char took[32];
    std::snprintf(took, sizeof took, "%.1f s", std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count());
    std::cerr << " done in " << took << "\n";
  }
}

}  // namespace

RunSummary run_scenario(const Scenario& scenario, const RunOptions& options) {
  const std::string label = options.source_label.empty() ? std::string("<scenario>") : options.source_label;
  // Reachability, once: the warnings and the mission's diagnosis both read it.
  const Reachability reach = source_reachability(scenario);
  const auto warnings = scenario_warnings(scenario, &reach);
  if (options.progress)
    for (const auto& w : warnings) std::cerr << "warning: " << label << ": " << w << "\n";

  InterruptGuard interrupts;
  check_not_a_link(options.out_dir);
  const std::string recovered = recover_run_folder(options.out_dir);
  if (options.progress && !recovered.empty()) std::cerr << "note: " << recovered << "\n";
  check_run_folder_replaceable(normalized_folder(options.out_dir));
  // Everything is written into a sibling staging folder; the previous run stays until the swap.
  StagedFolder folder(options.out_dir);
  const auto& out = folder.path();
  write_file_atomic(out / "scenario.resolved.json", scenario.json.dump(2) + "\n");

  MainRun main_run = simulate_main(scenario, options, out);
  const double leader_alone_time = leader_alone_time_to_source(scenario);  // the reference run
  RunSummary summary = make_summary(*main_run.sim, judge_mission(*main_run.sim, leader_alone_time, reach), warnings);
  const long steps_done = main_run.sim->steps_done();
  // The outputs (final.png, plots) read the trace back, not the simulation: its memory (Box2D, graph,
  // filters) goes before theirs comes.
  main_run.sim.reset();
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(main_run.trace_hash));
  summary.trace_hash = options.write_trace ? std::string(hex) : std::string();
  // Frames/plots first: summary.json is the last file, the mark of a finished run.
  write_outputs(scenario, options, out);
  check_interrupt(scenario, steps_done, options.out_dir);
  write_file_atomic(out / "summary.json", to_json(summary).dump(2) + "\n");
  folder.commit();
  return summary;
}

}  // namespace flockbox
