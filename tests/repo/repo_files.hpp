#pragma once
// The repository's tracked files: `git ls-files` when the checkout is a git work tree, otherwise a
// walk of the source tree that skips build folders (any folder holding a CMakeCache.txt) and .git.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "test_paths.hpp"

namespace fbtest {

inline std::vector<std::string> repository_files() {
  namespace fs = std::filesystem;
  const fs::path root = source_dir();
  std::vector<std::string> files;
  const std::string cmd = "git -C '" + root.string() + "' ls-files 2>/dev/null";
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char line[4096];
    while (std::fgets(line, sizeof line, p)) {
      std::string s(line);
      while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
      if (!s.empty() && fs::is_regular_file(root / s)) files.push_back(s);
    }
    const int rc = ::pclose(p);
    if (rc == 0 && !files.empty()) return files;
    files.clear();
  }
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path& p = it->path();
    if (it->is_directory() && (p.filename() == ".git" || fs::exists(p / "CMakeCache.txt"))) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(fs::relative(p, root).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace fbtest
