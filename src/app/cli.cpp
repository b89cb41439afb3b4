#include "app/cli.hpp"

#include <iostream>

namespace flockbox {
int run_cli(int, char**) {
  std::cerr << "flockbox: not built yet\n";
  return 2;
}
}  // namespace flockbox
