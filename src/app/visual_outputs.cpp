#include "app/visual_outputs.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "render/async_png_writer.hpp"
#include "render/renderer.hpp"
#include "sim/interrupt.hpp"
#include "sim/simulation.hpp"
#include "viz/frame_maker.hpp"
#include "viz/recorded_run.hpp"
#include "viz/run_plots.hpp"
#include "viz/run_series.hpp"

extern char** environ;  // POSIX: the environment handed to ffmpeg

namespace flockbox {
namespace {

std::string frame_name(long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06ld.png", index);
  return buf;
}

// FLOCKBOX_FONT overrides the TrueType font (default: DejaVu Sans from fonts-dejavu-core).
render::RendererDef renderer_def(std::pair<int, int> size) {
  render::RendererDef rd = render::DefaultRendererDef();
  rd.width = size.first;
  rd.height = size.second;
  if (const char* font = std::getenv("FLOCKBOX_FONT")) rd.font_path = font;
  return rd;
}

// Runs a program found on PATH with an argument vector: no shell ever sees a path, so a run folder
// named "x';touch INJECTED;'" stays a file name. Returns the exit status, or -1 when the program
// could not be started (ENOENT: not installed); 128 + signal when it was killed.
int spawn_and_wait(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// About 200 frames per run.
int default_frame_every(long steps) { return std::max<int>(1, static_cast<int>(steps / 200)); }

}  // namespace

void encode_video(const std::filesystem::path& run_dir) {
  // Absolute paths: a folder named "-x" must not read as an ffmpeg option.
  const auto dir = std::filesystem::absolute(run_dir);
  // ffmpeg writes into a fresh private folder (mkdtemp, mode 0700), so no planted name is written through.
  std::string stage = (dir / ".movie-XXXXXX").string();
  if (!::mkdtemp(stage.data())) {
    std::cerr << "note: cannot create a folder for movie.mp4 in " << run_dir.string() << " (" << std::strerror(errno)
              << "); no movie.mp4 written\n";
    return;
  }
  const auto tmp = std::filesystem::path(stage) / "movie.mp4";
  const int rc = spawn_and_wait({"ffmpeg", "-y", "-loglevel", "error", "-framerate", "30", "-i",
                                 (dir / "frames" / "frame_%06d.png").string(), "-pix_fmt", "yuv420p", "-vf",
                                 "pad=ceil(iw/2)*2:ceil(ih/2)*2", tmp.string()});
  std::error_code ec;
  if (rc == 0) {
    std::filesystem::rename(tmp, dir / "movie.mp4");
  } else if (rc == -1) {
    std::cerr << "note: --video needs ffmpeg (apt-get install ffmpeg); frames are in " << (run_dir / "frames").string()
              << "\n";
  } else {
    std::cerr << "note: ffmpeg failed; no movie.mp4 written (the run itself is fine)\n";
  }
  std::filesystem::remove_all(stage, ec);
}

namespace {

namespace fs = std::filesystem;
constexpr const char* kFramesComplete = ".complete";

// "'<path>'" (appended: gcc 12 warns falsely about "'" + std::string).
std::string quoted(const fs::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

// What a render writes into frames/: frame_NNNNNN.png, the completion mark and their temporaries.
bool is_frames_entry(const std::string& n) {
  const bool frame = n.rfind("frame_", 0) == 0 && n.size() > 10 && n.compare(n.size() - 4, 4, ".png") == 0;
  return frame || n == kFramesComplete || n.find(".tmp-") != std::string::npos;
}

// A render killed between moving frames/ aside and finishing leaves .frames.old-<pid> (issue 24, item 7).
// If the new frames/ carries the completion mark, the old set is stale: remove it. Otherwise the old set is
// the last complete one: it replaces the partial frames/. Returns one line saying what was done, or "".
std::string recover_frames(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> olds;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(".frames.old-", 0) == 0 && !e.is_symlink(ec)) olds.push_back(e.path());
  if (olds.empty()) return {};
  std::sort(olds.begin(), olds.end());
  const fs::path frames = dir / "frames";
  std::string what;
  if (fs::exists(frames / kFramesComplete, ec)) {
    what = "removed " + std::to_string(olds.size()) + " stale frame set(s) left by an interrupted render";
  } else {
    fs::remove_all(frames, ec);
    fs::rename(olds.back(), frames, ec);
    if (ec) return "could not restore " + olds.back().string() + ": " + ec.message();
    olds.pop_back();
    what = "restored frames/ from the frame set an interrupted render had moved aside";
  }
  for (const fs::path& p : olds) fs::remove_all(p, ec);
  return what;
}

// New frames go into an empty frames/: the old set (maybe at another interval or size) is moved aside,
// removed once the new set is complete (commit), or put back if rendering fails; a failed first render
// leaves no frames/ at all.
class FrameSetSwap {
 public:
  explicit FrameSetSwap(const fs::path& dir)
      : frames_(dir / "frames"), old_(dir / (".frames.old-" + std::to_string(::getpid()))) {
    std::error_code ec;
    fs::remove_all(old_, ec);
    had_ = fs::exists(frames_, ec);
    if (had_) fs::rename(frames_, old_);
  }
  ~FrameSetSwap() {  // not committed: the partial set goes, and the old one (if any) comes back
    if (committed_) return;
    std::error_code ec;
    fs::remove_all(frames_, ec);
    if (had_) fs::rename(old_, frames_, ec);
  }
  FrameSetSwap(const FrameSetSwap&) = delete;
  FrameSetSwap& operator=(const FrameSetSwap&) = delete;
  void commit() {
    write_file_atomic(frames_ / kFramesComplete, "complete\n");  // the new set is whole: the old one may go
    committed_ = true;
    std::error_code ec;
    fs::remove_all(old_, ec);
  }

 private:
  fs::path frames_, old_;
  bool had_ = false, committed_ = false;
};

}  // namespace

std::string render_output_problem(const fs::path& run_dir, const RenderFolderOptions& o) {
  std::error_code ec;
  for (const auto& [sub, written] : {std::pair{"frames", o.frames}, std::pair{"plots", o.plots}}) {
    const fs::path p = run_dir / sub;
    const fs::file_status st = fs::symlink_status(p, ec);
    if (fs::is_symlink(st))
      return quoted(p) + " is a symbolic link: render writes only into the run folder itself; remove the link";
    if (written && fs::exists(st) && !fs::is_directory(st))
      return quoted(p) + " is a file, not a folder flockbox made: render writes its " + sub +
             " there and never removes what it did not write; move it away";
  }
  if (o.frames)
    for (const auto& e : fs::directory_iterator(run_dir / "frames", ec))
      if (!is_frames_entry(e.path().filename().string()) || !e.is_regular_file(ec))
        return quoted(e.path()) + " was not written by flockbox: render replaces frames/ whole and never " +
               "removes what it did not write; move it out";
  const fs::file_status fin = fs::symlink_status(run_dir / "final.png", ec);
  if (fs::exists(fin) && !fs::is_regular_file(fin) && !fs::is_symlink(fin))
    return quoted(run_dir / "final.png") + " is not a file: render writes final.png there; move it away";
  return {};
}

void render_run_folder(const fs::path& run_dir, const RenderFolderOptions& o) {
  // First finish what an interrupted render left (its partial frames/ goes back to the set it replaced).
  if (const std::string note = recover_frames(run_dir); !note.empty()) std::cerr << "note: " << note << "\n";
  if (const std::string problem = render_output_problem(run_dir, o); !problem.empty()) throw std::invalid_argument(problem);
  // The trace streams through twice, one step in memory at a time: the first pass checks every row and
  // finds the camera (it must fit the whole run before the first frame), so a bad trace is refused before
  // anything is written; the second draws every step's trails, frames and plots.
  const viz::RecordedExtent extent =
      o.own_trace ? viz::read_recorded_extent(run_dir) : viz::check_recorded_trace(run_dir);
  viz::RecordedStepReader reader(run_dir);
  std::optional<FrameSetSwap> swap;
  if (o.frames) swap.emplace(run_dir);
  render::Renderer renderer(renderer_def(o.size));
  viz::FrameOptions fo;
  viz::read_render_options(reader.scenario(), fo);
  fo.width = o.size.first;
  fo.height = o.size.second;
  viz::FrameMaker maker(reader.scenario(), fo);
  maker.fit_camera(extent.box);
  viz::RunSeries series(reader.scenario());
  if (o.frames) std::filesystem::create_directories(run_dir / "frames");
  // --every counts simulation steps, as in `run`: a frame at the first recorded row of every
  // K-step window (every row when K is below the recording interval) and at the last row.
  const long every = o.frame_every > 0 ? o.frame_every : default_frame_every(extent.last_step + 1);
  long index = 0;
  render::AsyncPngWriter writer;  // deflates a frame while the next one renders
  const auto write = [&](const viz::RecordedStep& st, const std::filesystem::path& path) {
    writer.submit(path.string(), maker.image(st, renderer), maker.metadata(st));
  };
  viz::RecordedStep cur, next;
  bool have = reader.next(cur), first = true;
  long prev_step = 0;
  while (have) {
    // SIGINT/SIGTERM (under the command's InterruptGuard): unwind; the swap puts the previous frames/ back.
    if (const int sig = interrupt_signal())
      throw Interrupted(sig, "interrupted by " + signal_name(sig) + " at step " + std::to_string(cur.step) + "; " +
                                 run_dir.string() + " is as it was before this render");
    const bool more = reader.next(next);
    maker.push(cur);
    if (o.plots) series.add(cur);
    const bool window = first || cur.step / every != prev_step / every;
    if (o.frames && (window || !more)) write(cur, run_dir / "frames" / frame_name(index++));
    if (!more) {
      write(cur, run_dir / "final.png");
      break;
    }
    prev_step = cur.step;
    first = false;
    std::swap(cur, next);
  }
  if (o.plots) viz::write_run_plots(series, run_dir / "plots", renderer, 800, 600);
  writer.finish();
  if (swap) swap->commit();
}

void attach_visual_outputs(RunOptions& opt, const VisualOptions& vis) {
  if (!vis.frames && !vis.plots) return;
  struct Live {
    std::unique_ptr<render::Renderer> renderer;
    std::unique_ptr<viz::FrameMaker> maker;
    long index = 0;
    int every = 1;
    std::filesystem::path dir;  // the folder being written (run_scenario's staging folder)
    std::unique_ptr<render::AsyncPngWriter> writer;  // last: joined first, before the renderer goes
  };
  auto live = std::make_shared<Live>();
  const bool trace = opt.write_trace;
  opt.on_started = [live](const std::filesystem::path& dir) { live->dir = dir; };
  if (vis.frames) {
    opt.observer = [live, vis](const Simulation& sim, bool last) {
      const auto& out = live->dir;
      if (!live->maker) {
        live->renderer = std::make_unique<render::Renderer>(renderer_def(vis.size));
        viz::FrameOptions fo;
        viz::read_render_options(sim.scenario(), fo);
        fo.width = vis.size.first;
        fo.height = vis.size.second;
        live->maker = std::make_unique<viz::FrameMaker>(sim.scenario(), fo);
        live->every = vis.frame_every > 0 ? vis.frame_every : default_frame_every(sim.scenario().steps);
        live->writer = std::make_unique<render::AsyncPngWriter>();
        std::filesystem::create_directories(out / "frames");
      }
      const viz::RecordedStep step = viz::step_of(sim.data());
      live->maker->push(step);
      // Rendered here (the GL context is this thread's), deflated and written on the writer's thread
      // while the next steps run; every frame is on disk before the run goes on to its final outputs.
      if (sim.data().step % live->every == 0 || last)
        live->writer->submit((out / "frames" / frame_name(live->index++)).string(), live->maker->image(step, *live->renderer),
                             live->maker->metadata(step));
      // Interrupted: the run stops before the next step and removes its folder, so no write may be in flight.
      if (last || interrupt_signal() != 0) live->writer->finish();
    };
  }
  opt.finishing_label = std::string(vis.plots && trace ? "final.png and plots/" : "") +
                        (vis.video && vis.frames ? (vis.plots && trace ? " and movie.mp4" : "movie.mp4") : "");
  opt.on_finished = [vis, trace](const std::filesystem::path& run_dir) {
    if (vis.plots && trace) {
      RenderFolderOptions ro;
      ro.frames = false;
      ro.size = {800, 800};
      ro.own_trace = true;
      render_run_folder(run_dir, ro);
    }
    if (vis.video && vis.frames) encode_video(run_dir);
  };
}

}  // namespace flockbox
