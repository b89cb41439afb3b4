#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "app/sweep_plots.hpp"
#include "app/sweep_runner.hpp"
#include "app/visual_outputs.hpp"
#include "sim/run.hpp"

namespace flockbox {

int render_command(const RenderCommand& cmd) {
  namespace fs = std::filesystem;
  RenderFolderOptions o;
  o.frames = !cmd.no_frames;
  o.frame_every = cmd.frame_every;
  try {
    o.size = parse_size(cmd.size);
    if (cmd.frame_every < 0) throw std::invalid_argument("--every " + std::to_string(cmd.frame_every) + ": must be >= 1");
  } catch (const std::invalid_argument& e) {
    std::cerr << "flockbox render: error: " << e.what() << "\n";
    return 2;
  }
  const fs::path dir = cmd.run_dir;
  if (const std::string note = recover_run_folder(dir); !note.empty()) std::cerr << "note: " << note << "\n";
  if (!is_finished_run_folder(dir)) {
    std::cerr << "flockbox render: error: '" << dir.string()
              << "' is not a finished run folder (no summary.json): `flockbox run` writes one\n";
    return 2;
  }
  // New frames go into an empty frames/: the old ones (maybe at another interval or size) are moved
  // aside and removed once the new set is complete, or put back if rendering fails.
  const fs::path frames = dir / "frames", old_frames = dir / (".frames.old-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(old_frames, ec);
  const bool had_frames = o.frames && fs::exists(frames, ec);
  if (had_frames) fs::rename(frames, old_frames);
  try {
    render_run_folder(dir, o);
  } catch (...) {
    if (had_frames) {
      fs::remove_all(frames, ec);
      fs::rename(old_frames, frames, ec);
    }
    throw;
  }
  if (had_frames) fs::remove_all(old_frames, ec);
  std::cout << "rendered " << cmd.run_dir << (o.frames ? " (frames/, " : " (") << "final.png, plots/)\n";
  return 0;
}
int sweep_command(const SweepCommand& c, int, char**) {
  SweepOptions o;
  o.spec = c.spec;
  o.jobs = c.jobs;
  o.shard = c.shard;
  o.merge = c.merge;
  if (!c.out.empty()) {
    o.out = c.out;
  } else if (c.merge) {
    o.out = c.spec;
  } else {
    o.out = std::filesystem::path("renders") / "sweeps" / std::filesystem::path(c.spec).stem();
  }
  const int rc = sweep_main(o);
  // Plots once the results are complete: not per shard, and only on MPI rank 0.
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (rc == 0 && c.shard.empty() && (rank == nullptr || std::string(rank) == "0")) {
    for (const auto& f : write_sweep_plots(o.out)) std::cerr << "wrote " << (o.out / "plots" / f).string() << "\n";
  }
  return rc;
}

}  // namespace flockbox
