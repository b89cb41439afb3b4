#include <iostream>

#include "app/commands.hpp"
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
int sweep_command(const SweepCommand&, int, char**) {
  std::cerr << "flockbox sweep: not available in this build yet\n";
  return 1;
}
int worker_command(const WorkerCommand&) { return 1; }

}  // namespace flockbox
