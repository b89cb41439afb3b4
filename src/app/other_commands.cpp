#include <cstdlib>
#include <iostream>

#include "app/commands.hpp"
#include "app/sweep_plots.hpp"
#include "app/sweep_runner.hpp"
#include "app/visual_outputs.hpp"

namespace flockbox {

int render_command(const RenderCommand& cmd) {
  RenderFolderOptions o;
  o.frames = !cmd.no_frames;
  o.frame_every = cmd.frame_every;
  o.size = parse_size(cmd.size);
  render_run_folder(cmd.run_dir, o);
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
