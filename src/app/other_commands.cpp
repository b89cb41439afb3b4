#include <iostream>

#include "app/commands.hpp"

namespace flockbox {

int render_command(const RenderCommand&) {
  std::cerr << "flockbox render: not available in this build yet\n";
  return 1;
}
int sweep_command(const SweepCommand&, int, char**) {
  std::cerr << "flockbox sweep: not available in this build yet\n";
  return 1;
}
int worker_command(const WorkerCommand&) { return 1; }

}  // namespace flockbox
