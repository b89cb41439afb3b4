#pragma once
#include <stdexcept>
#include <string>

namespace flockbox {

/// Bad scenario input. The message names the file, the key, the value and the rule broken, in one line.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace flockbox
