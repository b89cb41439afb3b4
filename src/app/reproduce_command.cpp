#include <iostream>

#include "app/commands.hpp"

namespace flockbox {

int reproduce_command(const ReproduceCommand&) {
  std::cerr << "flockbox reproduce: not available in this build yet\n";
  return 1;
}

}  // namespace flockbox
