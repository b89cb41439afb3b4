#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>

namespace flockbox {

/// `text` with every control character (a newline inside a key or a token of the input, say) written as \uXXXX,
/// so a message built from input stays one line.
inline std::string one_line(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

/// Bad scenario input. The message names the file, the key, the value and the rule broken, in one line
/// (control characters from the input are escaped, see one_line).
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::string& what) : std::runtime_error(one_line(what)) {}
  explicit ScenarioError(const char* what) : ScenarioError(std::string(what)) {}
};

}  // namespace flockbox
