#pragma once
// Typed, path-tracking access to one JSON object. Every key read is remembered; finish() rejects
// the rest, so a typo never passes silently. Defaults are written back into `resolved()`.
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario/scenario_error.hpp"

namespace flockbox {

class JsonReader {
 public:
  /// `obj` must be an object; `path` is its dotted key ("" for the root); `file` names the source.
  JsonReader(const nlohmann::json& obj, std::string path, std::string file);

  /// A finite number inside Box2D's float32 range (|x| <= 3.4e38); tighter ranges are the caller's.
  double number(const std::string& key, double def);
  double number_required(const std::string& key);
  /// A number in [lo, hi] ("must be in [lo, hi] <unit>" otherwise).
  double number_in(const std::string& key, double def, double lo, double hi, const std::string& unit = "");
  /// An integer in [lo, hi], checked on the JSON value before any conversion (4294967298 never wraps).
  long integer(const std::string& key, long def, long lo, long hi);
  /// A seed: an integer in [0, 2^64 - 1].
  std::uint64_t seed(const std::string& key, std::uint64_t def);
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key, const std::string& def);
  /// One of `choices`.
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& choices);
  bool has(const std::string& key) const;
  /// Raw access (marks the key as used).
  const nlohmann::json* raw(const std::string& key);
  /// A sub-object; nullopt when absent (or null).
  std::optional<JsonReader> object(const std::string& key);

  /// Throws a ScenarioError for the first unknown key.
  void finish() const;

  /// "<file>: key 'path.key' = value: rule".
  [[noreturn]] void fail(const std::string& key, const nlohmann::json& value, const std::string& rule) const;
  [[noreturn]] void fail_rule(const std::string& rule) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  nlohmann::json& resolved() { return resolved_; }

 private:
  const nlohmann::json* obj_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
  nlohmann::json resolved_ = nlohmann::json::object();
};

/// Renders a JSON value short enough for a one-line message.
std::string short_json(const nlohmann::json& v);

/// Largest magnitude Box2D can hold (float32); every scenario number is checked against it.
inline constexpr double kFloat32Max = 3.4028234663852886e38;

/// `v` as an integer in [lo, hi], or nullopt when it is not an integral number in that range.
std::optional<long> integer_in_range(const nlohmann::json& v, long lo, long hi);

}  // namespace flockbox
