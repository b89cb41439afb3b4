#pragma once
// Typed, path-tracking access to one JSON object. Every key read is remembered; finish() rejects
// the rest, so a typo never passes silently. Defaults are written back into `resolved()`.
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/math_types.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {

/// What a null value means to a reader. The document kinds have always read nulls differently; each
/// keeps its own so every document loads to the values it did.
enum class JsonNulls {
  kNumbersRefused,  ///< scenario files: every null is refused ("leave the key out for the default")
  kAbsent,          ///< family and clutter documents: a null is the key left out
  kRefused,         ///< map and sweep documents: a null is a value of the wrong type, refused by the read's rule
};

/// How one document kind reads values: its nulls, and whether integer() takes a whole float (3.0).
struct JsonDialect {
  JsonNulls nulls = JsonNulls::kNumbersRefused;
  bool whole_floats_are_integers = true;
};
/// Scenario files (the loader).
inline constexpr JsonDialect kScenarioDialect{};
/// Family files and world.clutter specs: null is the default, integers are JSON integers.
inline constexpr JsonDialect kGeneratorDialect{JsonNulls::kAbsent, false};
/// world.map specs and sweep specs: null is refused, integers are JSON integers.
inline constexpr JsonDialect kStrictDialect{JsonNulls::kRefused, false};

class JsonReader {
 public:
  /// `obj` must be an object; `path` is its dotted key ("" for the root); `file` names the source.
  JsonReader(const nlohmann::json& obj, std::string path, std::string file);
  /// The same, read in `dialect` (sub-objects and array elements inherit it).
  JsonReader(const nlohmann::json& obj, std::string path, std::string file, JsonDialect dialect);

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
  /// An array of objects, one reader each (path "key[i]"); nullopt when absent; not an array: `rule`.
  std::optional<std::vector<JsonReader>> objects(const std::string& key, const std::string& rule);
  /// [x, y] in metres ("must be [x, y] in metres" otherwise).
  Vec2 vec2(const std::string& key, const Vec2& def);
  /// [x, y] in metres with |x|, |y| <= extent.
  Vec2 vec2(const std::string& key, const Vec2& def, double extent);
  /// Seeds as [s, ...] (distinct) or {"count": N, "start": S} (S, S+1, ..., N <= max_count); nullopt when absent.
  std::optional<std::vector<std::uint64_t>> seed_list(const std::string& key, long max_count);

  /// Throws a ScenarioError for the first unknown key.
  void finish() const;

  /// "<file>: key 'path.key' = value: rule".
  [[noreturn]] void fail(const std::string& key, const nlohmann::json& value, const std::string& rule) const;
  [[noreturn]] void fail_rule(const std::string& rule) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  nlohmann::json& resolved() { return resolved_; }
  const JsonDialect& dialect() const { return dialect_; }

 private:
  /// Marks `key` used; its value, or nullptr when absent (or null, unless the dialect refuses nulls).
  const nlohmann::json* given(const std::string& key);
  /// given(), with the value (or `def` when absent) written into resolved().
  const nlohmann::json* typed(const std::string& key, const nlohmann::json& def);

  const nlohmann::json* obj_;
  std::string path_;
  std::string file_;
  JsonDialect dialect_;
  std::set<std::string> used_;
  nlohmann::json resolved_ = nlohmann::json::object();
};

/// Renders a JSON value short enough for a one-line message.
std::string short_json(const nlohmann::json& v);
/// The one message of a bad value, "<file>: key '<key>' = <value>: <rule>" (JsonReader::fail, and code that
/// checks a document's keys after reading them).
[[noreturn]] void fail_key(const std::string& file, const std::string& key, const nlohmann::json& value,
                           const std::string& rule);
/// A number as messages print it (6 significant digits: 0.05, 1e+06).
std::string short_number(double x);

/// Largest magnitude Box2D can hold (float32); every scenario number is checked against it.
inline constexpr double kFloat32Max = 3.4028234663852886e38;

/// `v` as an integer in [lo, hi], or nullopt when it is not an integral number in that range.
std::optional<long> integer_in_range(const nlohmann::json& v, long lo, long hi);

/// Runs `read`; a ScenarioError leaves it as a std::invalid_argument with the same message (the callers of
/// the clutter, map and sweep-spec readers catch that).
template <class Read>
auto rethrow_as_invalid_argument(Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const ScenarioError& e) {
    throw std::invalid_argument(e.what());
  }
}

}  // namespace flockbox
