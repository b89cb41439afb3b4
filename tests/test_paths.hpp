#pragma once
// Where the tests find the source tree and a scratch folder.
#include "flockbox_source_dir.hpp"
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace fbtest {

inline std::filesystem::path source_dir() {
  if (const char* s = std::getenv("FLOCKBOX_SOURCE_DIR")) return s;
  return FLOCKBOX_SOURCE_DIR;
}

/// A fresh, empty scratch folder under the system temp dir.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("flockbox_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace fbtest
