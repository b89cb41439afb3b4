#pragma once
// Shared by the fuzz targets: a named error is the only acceptable failure, and the work per input
// stays small so that a 30 s run explores many inputs (the loader's own limits are tested in tests/).
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

namespace flockbox::fuzz {

/// A rejection must be one line naming things, never the JSON library's raw text. A syntax error
/// quotes the bytes it last read, so the marker only counts when the input does not contain it.
inline void check_message(const std::string& what, const std::string& input) {
  const bool raw = what.find("json.exception") != std::string::npos && input.find("json.exception") == std::string::npos;
  if (what.find('\n') != std::string::npos || raw) {
    std::fprintf(stderr, "fuzz: not a one-line named error: %s\n", what.c_str());
    std::abort();
  }
}

/// True when the document asks for more work than a fuzz input should do (many agents, many
/// attempts, many cells); such inputs are skipped, not failed.
template <class Json>
bool too_heavy(const Json& v, int depth = 0) {
  if (depth > 32) return true;
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string& k = it.key();
      const auto& x = it.value();
      if (x.is_number()) {
        const double d = x.template get<double>();
        if ((k == "count" && d > 64) || (k == "max_attempts" && d > 20000) || (k == "random_gaps" && d > 20)) return true;
      }
      if ((k == "values" && x.is_array() && x.size() > 64) || (k == "seeds" && x.is_array() && x.size() > 8)) return true;
      if (too_heavy(x, depth + 1)) return true;
    }
  } else if (v.is_array()) {
    if (v.size() > 256) return true;
    for (const auto& x : v)
      if (too_heavy(x, depth + 1)) return true;
  }
  return false;
}

}  // namespace flockbox::fuzz
