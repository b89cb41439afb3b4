#include "app/sweep_runner.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "io/atomic_file.hpp"
#include "io/folder_lock.hpp"
#include "scenario/memory_estimate.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/interrupt.hpp"
#include "sim/run.hpp"

#ifdef FLOCKBOX_HAVE_MPI
#include <mpi.h>
#endif

namespace flockbox {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

std::string duration(double s) {
  char buf[32];
  if (!(s >= 0) || s > 1e7) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, static_cast<int>(s) % 3600 / 60);
  return buf;
}

bool read_text(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

// Exit codes of a forked run (128 + signal: interrupted by SIGINT/SIGTERM from outside the sweep).
constexpr int kExitScenario = 3, kExitCrash = 4, kExitUnknown = 5, kExitEnvironment = 6;

// A full disk or quota reaches us as an exception whose text carries the OS reason.
bool disk_full(const std::string& what) {
  return what.find(std::strerror(ENOSPC)) != std::string::npos || what.find(std::strerror(EDQUOT)) != std::string::npos;
}

// The forked child: run the scenario, report errors through error.txt and the exit code.
[[noreturn]] void child_main(const SweepSpec& spec, const SweepRun& run, const fs::path& dir, const SweepOptions& opts,
                             pid_t parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive an interrupted sweep
  if (::getppid() != parent) ::_exit(90);
  int code = 0;
  std::string error;
  try {
    if (opts.before_run) opts.before_run(run);
    RunOptions ro;
    ro.out_dir = dir;
    ro.seed = run.seed;
    ro.write_trace = spec.keep_traces;
    ro.progress = false;
    ro.source_label = spec.base_label + " [" + spec.cells[static_cast<std::size_t>(run.cell)].id + "]";
    run_scenario(spec.scenario_of ? spec.scenario_of(run) : cell_scenario(spec, spec.cells[static_cast<std::size_t>(run.cell)]),
                 ro);
  } catch (const Interrupted& e) {
    code = e.exit_code(), error = std::string("environment: ") + e.what();
  } catch (const ScenarioError& e) {
    code = kExitScenario, error = std::string("scenario error: ") + e.what();
  } catch (const std::bad_alloc&) {
    code = kExitEnvironment, error = "environment: out of memory";
  } catch (const std::exception& e) {
    const bool full = disk_full(e.what());
    code = full ? kExitEnvironment : kExitCrash, error = std::string(full ? "environment: " : "error: ") + e.what();
  } catch (...) {
    code = kExitUnknown, error = "unknown exception";
  }
  if (code != 0) {
    try {
      write_file_atomic(dir / "error.txt", error);
    } catch (...) {
    }
  }
  ::_exit(code);
}

struct Child {
  SweepRun run;
  pid_t pid = -1;
  Clock::time_point start;
};

Child spawn(const SweepSpec& spec, const SweepRun& run, const fs::path& out, const SweepOptions& opts) {
  const fs::path dir = out / run.folder;
  // The sweep owns its run folders: a retried run starts from nothing (no stale error.txt/result.json).
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(errno));
  if (pid == 0) child_main(spec, run, dir, opts, parent);
  return {run, pid, Clock::now()};
}

RunRecord make_record(const SweepSpec& spec, const SweepRun& run) {
  RunRecord r;
  r.run = run.index;
  r.cell = run.cell;
  r.seed_index = run.seed_index;
  r.seed = run.seed;
  r.cell_id = spec.cells[static_cast<std::size_t>(run.cell)].id;
  r.axis_values = spec.cells[static_cast<std::size_t>(run.cell)].values;
  return r;
}

// Turns a finished child into a record (reads summary.json / error.txt).
RunRecord finish(const SweepSpec& spec, const Child& c, int status, bool timed_out, double timeout, const fs::path& out) {
  RunRecord r = make_record(spec, c.run);
  const fs::path dir = out / c.run.folder;
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - c.start).count();
  std::string text;
  const bool have_error = read_text(dir / "error.txt", text);
  if (timed_out) {
    r.error = "timeout: killed after " + duration(timeout);
    r.failure = kFailureTimeout;
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    if (read_text(dir / "summary.json", text)) {
      try {
        fill_metrics(r, summary_from_json(json::parse(text), (dir / "summary.json").string()));
        r.ok = true;
      } catch (const std::exception& e) {
        r.error = std::string("unreadable summary.json: ") + e.what();
      }
    } else {
      r.error = "run finished without summary.json";
    }
    if (!r.ok) r.failure = kFailureCrash;
  } else if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    r.failure = code == kExitScenario                       ? kFailureScenario
                : code == kExitEnvironment || code >= 128 ? kFailureEnvironment
                                                          : kFailureCrash;
    r.error = have_error ? text
              : code == kExitEnvironment ? "environment: the run failed and could not write error.txt (disk full?)"
                                         : "exit code " + std::to_string(code);
  } else if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    // Signals nobody in the run sends itself: the OOM killer, a user, the batch system.
    const bool outside = sig == SIGKILL || sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
    r.failure = outside ? kFailureEnvironment : kFailureCrash;
    r.error = std::string(outside ? "environment: killed by signal " : "crashed: killed by signal ") + std::to_string(sig) +
              " (" + strsignal(sig) + ")" + (outside ? " from outside the sweep" : "");
  } else {
    r.failure = kFailureCrash;
    r.error = "unknown wait status " + std::to_string(status);
  }
  if (r.error.size() > 2000) r.error.resize(2000);
  return r;
}

RunRecord execute_blocking(const SweepSpec& spec, const SweepRun& run, const fs::path& out, const SweepOptions& opts,
                           double timeout) {
  Child c = spawn(spec, run, out, opts);
  int status = 0;
  while (true) {
    const pid_t w = ::waitpid(c.pid, &status, timeout > 0 ? WNOHANG : 0);
    if (w == c.pid) return finish(spec, c, status, false, timeout, out);
    if (w < 0 && errno != EINTR) throw std::runtime_error(std::string("sweep: waitpid: ") + std::strerror(errno));
    if (timeout > 0 && std::chrono::duration<double>(Clock::now() - c.start).count() > timeout) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      return finish(spec, c, status, true, timeout, out);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void write_result(const SweepSpec& spec, const RunRecord& r, const fs::path& out, const SweepRun& run) {
  write_file_atomic(out / run.folder / "result.json", record_to_json(r, spec).dump(2) + "\n");
}

class Progress {
 public:
  Progress(bool on, std::string name, long total, long skipped, long retried)
      : on_(on), name_(std::move(name)), total_(total), skipped_(skipped), start_(Clock::now()) {
    if (on_ && skipped_ > 0) std::cerr << name_ << ": " << skipped_ << " of " << total_ << " runs already done\n";
    if (on_ && retried > 0)
      std::cerr << name_ << ": retrying " << retried
                << " runs that crashed, failed for an environmental reason or lost their summary.json\n";
  }
  void done(const RunRecord& r) {
    ++executed_;
    failed_ += !r.ok;
    if (!on_) return;
    const double el = std::chrono::duration<double>(Clock::now() - start_).count();
    const long remaining = total_ - skipped_ - executed_;
    const double eta = executed_ > 0 ? el / static_cast<double>(executed_) * static_cast<double>(remaining) : -1.0;
    std::cerr << name_ << ": " << skipped_ + executed_ << "/" << total_ << " done, " << failed_
              << " failed, ETA " << duration(eta) << "  [" << r.cell_id << " seed " << r.seed << ": "
              << (r.ok ? "ok" : "FAILED (" + r.failure + "): " + r.error.substr(0, 160)) << "]\n";
  }
  long recorded() const { return skipped_ + executed_; }

 private:
  bool on_;
  std::string name_;
  long total_, skipped_, executed_ = 0, failed_ = 0;
  Clock::time_point start_;
};

// Selected runs of this shard and those still to do: no result.json yet, a failure of the environment
// (disk full, killed from outside), which says nothing about the run, or a crash (a bug, or a folder
// disturbed from outside, as by two sessions in one folder before it was locked): both are retried.
struct Selection {
  std::vector<SweepRun> selected;
  std::vector<SweepRun> todo;
  long retried = 0;
  std::vector<std::string> damaged;  ///< folders of finished runs whose summary.json is missing or unreadable
};

// A finished run's summary.json is there and is a JSON object (truncated, emptied or deleted after the run:
// the run is done again rather than scored from its result.json alone).
bool summary_intact(const fs::path& dir) {
  std::string text;
  if (!read_text(dir / "summary.json", text)) return false;
  const json j = json::parse(text, nullptr, false);
  return !j.is_discarded() && j.is_object();
}
Selection select(const SweepSpec& spec, const SweepOptions& opts, const fs::path& out) {
  Selection s;
  int i = 0, n = 1;
  if (!opts.shard.empty()) std::tie(i, n) = parse_shard(opts.shard);
  for (const SweepRun& r : spec.runs) {
    if (r.index % n != i) continue;
    s.selected.push_back(r);
    std::string text;
    if (!read_text(out / r.folder / "result.json", text)) {
      s.todo.push_back(r);
      continue;
    }
    try {
      const RunRecord rec = record_from_json(json::parse(text));
      if (!rec.ok && (rec.failure == kFailureEnvironment || rec.failure == kFailureCrash)) {
        s.todo.push_back(r), ++s.retried;
      } else if (rec.ok && !summary_intact(out / r.folder)) {  // result.json says done, its run folder disagrees
        s.todo.push_back(r), ++s.retried;
        s.damaged.push_back(r.folder);
      }
    } catch (const std::exception&) {
      s.todo.push_back(r);  // unreadable: run again
    }
  }
  return s;
}

// Said even when quiet: results would otherwise change under the user without a word.
void warn_damaged(const std::string& what, const Selection& sel) {
  for (std::size_t k = 0; k < sel.damaged.size() && k < 5; ++k)
    std::cerr << what << ": warning: " << sel.damaged[k] << "/summary.json is missing or unreadable; running it again\n";
  if (sel.damaged.size() > 5) std::cerr << what << ": warning: " << sel.damaged.size() - 5 << " more such runs\n";
}

std::vector<RunRecord> collect(const SweepSpec& plan, const fs::path& out, int shard = 0, int shards = 1) {
  std::vector<RunRecord> records;
  for (const SweepRun& run : plan.runs) {
    if (run.index % shards != shard) continue;
    std::string text;
    if (!read_text(out / run.folder / "result.json", text)) continue;
    try {
      records.push_back(record_from_json(json::parse(text)));
    } catch (const std::exception& e) {
      throw std::runtime_error((out / run.folder / "result.json").string() + ": " + e.what());
    }
  }
  return records;  // plan order = cell, then seed
}

// Without a shard: results.csv and aggregate.csv over every run on disk. With --shard i/N:
// results.shard-i-of-N.csv with this shard's runs only, so that shards sharing one folder never
// overwrite each other's table; --merge then writes results.csv and aggregate.csv.
SweepReport write_outputs(const SweepSpec& plan, const fs::path& out, const SweepOptions& opts) {
  const std::string& shard = opts.shard;
  SweepReport rep;
  rep.out = out;
  rep.total = static_cast<long>(plan.runs.size());
  int i = 0, n = 1;
  if (!shard.empty()) std::tie(i, n) = parse_shard(shard);
  const auto records = collect(plan, out, i, n);
  rep.aggregates = aggregate_records(plan, records);
  for (const auto& r : records) rep.failed += !r.ok;
  if (opts.write_tables && shard.empty()) {
    opts.write_tables(plan, records, out);
    return rep;
  }
  if (!shard.empty()) {
    write_file_atomic(out / shard_results_name(shard), results_csv(plan, records));
    return rep;
  }
  write_file_atomic(out / "results.csv", results_csv(plan, records));
  write_file_atomic(out / "aggregate.csv", aggregate_csv(plan, rep.aggregates));
  return rep;
}

SweepSpec read_plan(const fs::path& out) {
  std::string text;
  if (!read_text(out / "sweep.json", text))
    throw std::invalid_argument("sweep --merge: key 'out' = \"" + out.string() + "\": no sweep.json in this folder");
  try {
    return plan_from_json(json::parse(text));
  } catch (const json::exception& e) {
    throw std::invalid_argument((out / "sweep.json").string() + ": " + e.what());
  }
}

constexpr const char* kLockName = ".flockbox.lock";

// A lock file, or a temporary of sweep.json: what a session starting right now (or a killed one) has
// written before its sweep.json is in place.
bool is_session_start_name(const std::string& n) {
  return n.rfind(kLockName, 0) == 0 || n.rfind("sweep.json.tmp-", 0) == 0;
}

// The one folder rule (docs/sweeps.md): only a folder this program made is written into. A sweep or an
// eval folder is marked by its sweep.json; any other non-empty folder (but for what a session starting
// right now writes first) is refused before a run starts. Checked before the lock is taken (no lock file
// goes into a user's folder) and again under it (when nobody else can be writing).
void check_sweep_folder(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw std::invalid_argument("key 'out' = \"" + out.string() + "\": is a file, not a folder; use another --out");
  if (!fs::is_directory(out, ec) || fs::is_regular_file(out / "sweep.json", ec)) return;
  for (const auto& e : fs::directory_iterator(out, ec))
    if (!is_session_start_name(e.path().filename().string()))
      throw std::invalid_argument("key 'out' = \"" + out.string() +
                                  "\": is not empty and holds no sweep.json (not a folder flockbox made); use another "
                                  "--out or empty it");
}

// One session per folder (docs/sweeps.md): a whole-folder session (no --shard, or --merge) holds
// <out>/.flockbox.lock exclusively; a shard shares it and holds <out>/.flockbox.lock.shard-i-of-N
// exclusively, so the shards of one plan run side by side while the same shard twice, or a shard beside
// a whole-folder session, is refused naming the holder. Released when the session ends, however it ends.
struct SweepFolderLock {
  std::optional<FolderLock> folder, shard;
};

std::string shard_lock_name(int i, int n) {
  return std::string(kLockName) + ".shard-" + std::to_string(i) + "-of-" + std::to_string(n);
}

// Who holds a shard lock of `out` other than `own` (and, when `other_n` > 0, of another N than that): the
// holder to name when shards refuse a whole-folder session, or a shard of another split. "" if nobody.
std::string shard_holder(const fs::path& out, const std::string& own = "", int other_n = 0) {
  std::error_code ec;
  const std::string prefix = std::string(kLockName) + ".shard-";
  const std::string same_n = "-of-" + std::to_string(other_n);
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name == own) continue;
    if (other_n > 0 && name.size() >= same_n.size() && name.compare(name.size() - same_n.size(), same_n.size(), same_n) == 0)
      continue;
    if (std::string h = folder_lock_holder(e.path()); !h.empty()) return h;
  }
  return "";
}

SweepFolderLock lock_sweep_folder(const fs::path& out, const SweepOptions& opts) {
  check_sweep_folder(out);
  fs::create_directories(out);
  const bool whole = opts.shard.empty() || opts.merge;
  const std::string purpose =
      "flockbox " + opts.command + (opts.merge ? " --merge" : whole ? "" : " --shard " + opts.shard);
  SweepFolderLock lock;
  try {
    lock.folder.emplace(out, kLockName, whole ? FolderLock::Mode::exclusive : FolderLock::Mode::shared, purpose);
    if (!whole) {
      const auto [i, n] = parse_shard(opts.shard);
      lock.shard.emplace(out, shard_lock_name(i, n), FolderLock::Mode::exclusive, purpose);
      // Shards of another split (0/2 beside 0/3) would run the same runs.
      if (const std::string other = shard_holder(out, shard_lock_name(i, n), n); !other.empty())
        throw FolderLockBusy(out / kLockName, other);
    }
    for (const auto* l : {&lock.folder, &lock.shard})
      if (*l && !(*l)->stale_holder().empty() && opts.progress)
        std::cerr << "note: " << (*l)->file().string() << ": took over the lock of a session that ended without "
                  << "releasing it (" << (*l)->stale_holder() << ")\n";
  } catch (const FolderLockBusy& e) {
    throw std::invalid_argument("key 'out' = \"" + out.string() + "\": in use by " +
                                (!e.holder().empty() ? e.holder()
                                 : !shard_holder(out).empty() ? shard_holder(out)
                                                              : std::string("the shards of a sweep")) +
                                " (lock file " +
                                e.file().string() + "); wait for it to end or use another --out");
  }
  return lock;
}

void write_plan(const SweepSpec& spec, const fs::path& out) {
  check_sweep_folder(out);
  fs::create_directories(out);
  const std::string plan = plan_to_json(spec).dump(2) + "\n";
  std::string old;
  if (read_text(out / "sweep.json", old) && old != plan) {
    // A different plan in the same folder would mix results: refuse unless only metadata differs.
    const json a = json::parse(old, nullptr, false), b = json::parse(plan);
    if (a.is_discarded() || !a.is_object())
      throw std::invalid_argument((out / "sweep.json").string() + ": " +
                                  (a.is_discarded() ? "not valid JSON" : "not a JSON object") +
                                  ": not a sweep plan flockbox wrote; remove it or use another --out");
    if (a.value("axes", json()) != b.value("axes", json()) || a.value("seeds", json()) != b.value("seeds", json()) ||
        a.value("steps", json()) != b.value("steps", json()))
      throw std::invalid_argument("sweep: key 'out' = \"" + out.string() +
                                  "\": holds a different sweep (axes/seeds/steps differ); use another --out");
  }
  write_file_atomic(out / "sweep.json", plan);
}

double effective_timeout(const SweepSpec& spec, const SweepOptions& opts) {
  return opts.timeout >= 0 ? opts.timeout : spec.timeout;
}

void check_options(const SweepOptions& opts) {
  if (opts.out.empty()) throw std::invalid_argument("sweep: key 'out' is empty: an output folder is required");
  if (opts.jobs < 1 || opts.jobs > 1024)
    throw std::invalid_argument("sweep: key 'jobs' = " + std::to_string(opts.jobs) + ": must be in [1, 1024]");
  if (!opts.shard.empty()) parse_shard(opts.shard);
}

// Up to `capacity` forked runs at a time in this process.
class Pool {
 public:
  Pool(const SweepSpec& spec, const SweepOptions& opts, double timeout, int capacity)
      : spec_(spec), opts_(opts), timeout_(timeout), capacity_(capacity) {}
  ~Pool() { stop_all(); }
  bool has_room() const { return static_cast<int>(active_.size()) < capacity_; }
  bool empty() const { return active_.empty(); }
  void start(const SweepRun& run) {
    Child c = spawn(spec_, run, opts_.out, opts_);
    active_.emplace(c.pid, c);
  }
  /// Finished (or timed-out) runs since the last call, each with its result.json written.
  std::vector<RunRecord> reap() {
    std::vector<RunRecord> done;
    for (auto it = active_.begin(); it != active_.end();) {
      int status = 0;
      const pid_t w = ::waitpid(it->first, &status, WNOHANG);
      bool timed_out = false;
      if (w == 0 && timeout_ > 0 && std::chrono::duration<double>(Clock::now() - it->second.start).count() > timeout_) {
        ::kill(it->first, SIGKILL);
        ::waitpid(it->first, &status, 0);
        timed_out = true;
      } else if (w == 0 || (w < 0 && errno == EINTR)) {
        ++it;
        continue;
      } else if (w < 0) {
        throw std::runtime_error(std::string("sweep: waitpid: ") + std::strerror(errno));
      }
      // Reaped: forget the child before anything can throw, or stop_all() would wait for it for ever.
      const Child c = it->second;
      it = active_.erase(it);
      const RunRecord r = finish(spec_, c, status, timed_out, timeout_, opts_.out);
      try {
        write_result(spec_, r, opts_.out, c.run);
      } catch (const std::exception& e) {
        throw std::runtime_error("cannot record run " + std::to_string(c.run.index) + " (" + r.cell_id + " seed " +
                                 std::to_string(r.seed) + "): " + e.what() +
                                 "; stopped, the same command resumes once the cause is fixed");
      }
      done.push_back(r);
    }
    return done;
  }
  /// Interrupted: SIGTERM every run (each stops at a step boundary and removes its temporaries),
  /// SIGKILL after 5 s; nothing is recorded for them, so a resume runs them again.
  void stop_all() {
    for (const auto& [pid, c] : active_) ::kill(pid, SIGTERM);
    const auto t0 = Clock::now();
    while (!active_.empty()) {
      for (auto it = active_.begin(); it != active_.end();) {
        int status = 0;
        const pid_t w = ::waitpid(it->first, &status, WNOHANG);
        if (w == it->first || (w < 0 && errno == ECHILD)) {  // ECHILD: already reaped elsewhere
          it = active_.erase(it);
        } else {
          if (Clock::now() - t0 > std::chrono::seconds(5)) ::kill(it->first, SIGKILL);
          ++it;
        }
      }
      if (!active_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  long active() const { return static_cast<long>(active_.size()); }

 private:
  const SweepSpec& spec_;
  const SweepOptions& opts_;
  double timeout_;
  int capacity_;
  std::map<pid_t, Child> active_;
};

[[noreturn]] void throw_interrupted(const std::string& command, const std::string& name, int sig, long recorded,
                                    long total, long discarded) {
  throw Interrupted(sig, command + " " + name + " interrupted by " + signal_name(sig) + ": " + std::to_string(recorded) +
                             " of " + std::to_string(total) + " runs recorded, " + std::to_string(discarded) +
                             " in flight discarded; the same command resumes");
}

SweepReport run_local(const SweepSpec& spec, const SweepOptions& opts) {
  const fs::path& out = opts.out;
  const SweepFolderLock lock = lock_sweep_folder(out, opts);
  write_plan(spec, out);
  const Selection sel = select(spec, opts, out);
  warn_damaged(opts.command + " " + spec.name, sel);
  const double timeout = effective_timeout(spec, opts);
  Progress progress(opts.progress, opts.command + " " + spec.name, static_cast<long>(sel.selected.size()),
                    static_cast<long>(sel.selected.size() - sel.todo.size()), sel.retried);
  std::deque<SweepRun> pending(sel.todo.begin(), sel.todo.end());
  Pool pool(spec, opts, timeout, opts.jobs);
  long executed = 0;
  while (!pending.empty() || !pool.empty()) {
    if (const int sig = interrupt_signal()) {
      const long discarded = pool.active();
      pool.stop_all();
      throw_interrupted(opts.command, spec.name, sig, progress.recorded(), static_cast<long>(sel.selected.size()), discarded);
    }
    while (!pending.empty() && pool.has_room()) {
      pool.start(pending.front());
      pending.pop_front();
    }
    const auto done = pool.reap();
    for (const RunRecord& r : done) progress.done(r), ++executed;
    if (done.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  SweepReport rep = write_outputs(spec, out, opts);
  rep.selected = static_cast<long>(sel.selected.size());
  rep.skipped = static_cast<long>(sel.selected.size() - sel.todo.size());
  rep.executed = executed;
  return rep;
}

#ifdef FLOCKBOX_HAVE_MPI
constexpr int kTagReady = 1, kTagResult = 2, kTagTask = 3, kTagStop = 4;

// Rank 0 hands out runs and runs them too (one forked run at a time, like every worker), so that
// `mpirun -np 2` has two processes working.
SweepReport run_mpi_master(const SweepSpec& spec, const SweepOptions& opts, int size) {
  const fs::path& out = opts.out;
  const Selection sel = select(spec, opts, out);
  warn_damaged(opts.command + " " + spec.name, sel);
  Progress progress(opts.progress, opts.command + " " + spec.name, static_cast<long>(sel.selected.size()),
                    static_cast<long>(sel.selected.size() - sel.todo.size()), sel.retried);
  Pool pool(spec, opts, effective_timeout(spec, opts), 1);
  std::size_t next = 0;
  int workers = size - 1, sig = 0;
  long executed = 0, discarded = 0;
  while (workers > 0 || !pool.empty() || next < sel.todo.size()) {
    if (!sig && (sig = interrupt_signal())) {
      discarded = pool.active() + static_cast<long>(sel.todo.size() - next);
      pool.stop_all();
      next = sel.todo.size();  // nothing more is handed out; workers stop at their next request
    }
    bool busy = false;
    if (pool.has_room() && next < sel.todo.size()) pool.start(sel.todo[next++]), busy = true;
    for (const RunRecord& r : pool.reap()) progress.done(r), ++executed, busy = true;
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      busy = true;
      int len = 0;
      MPI_Get_count(&st, MPI_CHAR, &len);
      std::string buf(static_cast<std::size_t>(len), '\0');
      MPI_Recv(buf.data(), len, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (st.MPI_TAG == kTagResult) {
        const RunRecord r = record_from_json(json::parse(buf));
        write_result(spec, r, out, spec.runs[static_cast<std::size_t>(r.run)]);
        progress.done(r);
        ++executed;
      }
      if (next < sel.todo.size()) {
        long idx = sel.todo[next++].index;
        MPI_Send(&idx, 1, MPI_LONG, st.MPI_SOURCE, kTagTask, MPI_COMM_WORLD);
      } else {
        long none = -1;
        MPI_Send(&none, 1, MPI_LONG, st.MPI_SOURCE, kTagStop, MPI_COMM_WORLD);
        --workers;
      }
    }
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (sig) throw_interrupted(opts.command, spec.name, sig, progress.recorded(), static_cast<long>(sel.selected.size()), discarded);
  SweepReport rep = write_outputs(spec, out, opts);
  rep.selected = static_cast<long>(sel.selected.size());
  rep.skipped = static_cast<long>(sel.selected.size() - sel.todo.size());
  rep.executed = executed;
  return rep;
}

void run_mpi_worker(const SweepSpec& spec, const SweepOptions& opts) {
  const double timeout = effective_timeout(spec, opts);
  MPI_Send(nullptr, 0, MPI_CHAR, 0, kTagReady, MPI_COMM_WORLD);
  while (true) {
    long idx = -1;
    MPI_Status st;
    MPI_Recv(&idx, 1, MPI_LONG, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kTagStop) return;
    const SweepRun& run = spec.runs.at(static_cast<std::size_t>(idx));
    const std::string msg = record_to_json(execute_blocking(spec, run, opts.out, opts, timeout), spec).dump();
    MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
  }
}

bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
#endif

}  // namespace

std::pair<int, int> parse_shard(const std::string& shard) {
  const auto slash = shard.find('/');
  int i = -1, n = -1;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    i = std::stoi(shard.substr(0, slash), &a);
    n = std::stoi(shard.substr(slash + 1), &b);
    if (a != slash || b != shard.size() - slash - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::invalid_argument("sweep: key 'shard' = \"" + shard + "\": must be i/N with integers 0 <= i < N");
  }
  if (n < 1 || i < 0 || i >= n)
    throw std::invalid_argument("sweep: key 'shard' = \"" + shard + "\": must be i/N with 0 <= i < N");
  return {i, n};
}

std::string shard_results_name(const std::string& shard) {
  const auto [i, n] = parse_shard(shard);
  return "results.shard-" + std::to_string(i) + "-of-" + std::to_string(n) + ".csv";
}

void validate_sweep_cells(const SweepSpec& spec) {
  if (spec.scenario_of) {  // generated scenarios (flockbox eval): check every run's document
    for (const SweepRun& run : spec.runs) {
      const SweepCell& cell = spec.cells[static_cast<std::size_t>(run.cell)];
      validate_scenario(spec.scenario_of(run), spec.base_label + " [" + cell.id + "]");
    }
    return;
  }
  for (const SweepCell& cell : spec.cells) {
    json doc = cell_scenario(spec, cell);
    if (!spec.seeds.empty()) doc["seed"] = spec.seeds.front();
    try {
      validate_scenario(doc, spec.base_label + " [" + cell.id + "]");
    } catch (const ScenarioError& e) {
      throw ScenarioError("sweep " + spec.source + ": cell '" + cell.id + "' is not a valid scenario (nothing was run): " +
                          e.what());
    }
  }
}

SweepReport run_sweep(const SweepSpec& spec, const SweepOptions& opts) {
  check_options(opts);
  validate_sweep_cells(spec);
  InterruptGuard interrupts;
#ifdef FLOCKBOX_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (opts.use_mpi && initialized) {
    int size = 1, rank = 0;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (size > 1) {
      std::optional<SweepFolderLock> lock;  // rank 0 writes every file of the folder
      if (rank == 0) lock.emplace(lock_sweep_folder(opts.out, opts)), write_plan(spec, opts.out);
      MPI_Barrier(MPI_COMM_WORLD);
      if (rank == 0) return run_mpi_master(spec, opts, size);
      run_mpi_worker(spec, opts);
      SweepReport rep;
      rep.out = opts.out;
      return rep;
    }
  }
#endif
  return run_local(spec, opts);
}

SweepReport merge_sweep(const fs::path& out, const SweepOptions& opts) {
  const SweepSpec plan = read_plan(out);
  SweepOptions merged = opts;
  merged.shard.clear();
  merged.merge = true;
  const SweepFolderLock lock = lock_sweep_folder(out, merged);
  SweepReport rep = write_outputs(plan, out, merged);
  rep.selected = rep.total;
  return rep;
}

std::vector<CellAggregate> load_sweep_aggregates(const fs::path& out) {
  const SweepSpec plan = read_plan(out);
  return aggregate_records(plan, collect(plan, out));
}

std::vector<RunRecord> load_sweep_records(const fs::path& out) { return collect(read_plan(out), out); }

int sweep_session(const std::string& command, bool use_mpi, const std::function<void(int rank)>& body) {
  bool we_initialized_mpi = false;
  int rank = 0;
#ifdef FLOCKBOX_HAVE_MPI
  if (use_mpi && launched_by_mpirun()) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      MPI_Init(nullptr, nullptr);
      we_initialized_mpi = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  }
#endif
  (void)use_mpi;
  int code = 0;
  try {
    body(rank);
  } catch (const Interrupted& e) {
    if (rank == 0) std::cerr << "flockbox " << e.what() << "\n";
    code = e.exit_code();
  } catch (const std::invalid_argument& e) {
    std::cerr << "flockbox " << command << ": error: " << e.what() << "\n";
    code = 2;
  } catch (const ScenarioError& e) {
    std::cerr << "flockbox " << command << ": error: " << e.what() << "\n";
    code = 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "flockbox " << command << ": error: " << kOutOfMemory << "\n";
    code = 1;
  } catch (const std::exception& e) {
    std::cerr << "flockbox " << command << ": error: " << e.what() << "\n";
    code = 1;
  }
#ifdef FLOCKBOX_HAVE_MPI
  if (we_initialized_mpi) {
    if (code != 0) MPI_Abort(MPI_COMM_WORLD, code);  // a bad spec on one rank stops every rank
    MPI_Finalize();
  }
#endif
  (void)we_initialized_mpi;
  return code;
}

int sweep_main(const SweepOptions& in) {
  SweepOptions opts = in;
  return sweep_session("sweep", opts.use_mpi && !opts.merge, [&](int rank) {
    if (opts.merge) {
      const fs::path out = !opts.out.empty() ? opts.out : fs::path(opts.spec);
      if (out.empty()) throw std::invalid_argument("sweep --merge: key 'out' is empty: give the sweep output folder");
      const SweepReport rep = merge_sweep(out, opts);
      if (opts.progress)
        std::cerr << "sweep: merged " << rep.total << " planned runs in " << out.string() << " (" << rep.failed
                  << " failed)\n";
    } else {
      if (opts.spec.empty()) throw std::invalid_argument("sweep: key 'spec' is empty: give a sweep JSON file");
      const SweepSpec spec = load_sweep_spec(opts.spec);
      if (opts.out.empty()) opts.out = fs::path("renders") / "sweeps" / spec.name;
      const SweepReport rep = run_sweep(spec, opts);
      if (rank == 0 && opts.progress)
        std::cerr << "sweep " << spec.name << ": " << rep.selected << " runs (" << rep.skipped << " resumed, "
                  << rep.executed << " run now, " << rep.failed << " failed) -> "
                  << (opts.shard.empty() ? (opts.out / "results.csv").string() + ", " +
                                               (opts.out / "aggregate.csv").string()
                                         : (opts.out / shard_results_name(opts.shard)).string() +
                                               " (after the last shard: flockbox sweep " + opts.out.string() +
                                               " --merge)")
                  << "\n";
    }
  });
}

}  // namespace flockbox
