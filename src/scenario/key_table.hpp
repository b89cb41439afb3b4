#pragma once
// One row per scenario key (docs/scenario-schema.md): the key, the member of the component's own Def
// struct it binds to, its rule, unit, meaning and when it applies. The member's initializer in that Def
// struct is the key's only default: a row reads "absent" as "keep what the Def holds". read_section()
// reads one JSON object into a Def through its table; the same rows print `flockbox keys` and the
// docs' key tables, so a key is written once.
#include <cstdint>
#include <functional>
#include <optional>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/math_types.hpp"
#include "scenario/json_reader.hpp"

namespace flockbox {

/// What a row says of its key, with no Def type: for `flockbox keys`, docs and tests.
struct KeyDoc {
  std::string key;      ///< full dotted key, e.g. "safety.d_r"
  std::string type;     ///< number, integer, boolean, string, seed, [x, y], object, array
  std::string def;      ///< the default as JSON, or "required", "auto", "none" (absent unless given)
  std::string rule;     ///< range or choices; cross-key rules are named here too
  std::string unit;     ///< "m", "s", "signal/m", ... ("" when unitless)
  std::string meaning;  ///< one line
  std::string applies;  ///< when the key is read, e.g. "followers.law = \"orientation_free\""; empty: always
};

/// The range rule of a number key. Every number is also finite and within Box2D's float32 range.
struct NumberRule {
  enum class Kind { kAny, kPositive, kNonNegative, kIn, kLength, kMagnitude };
  Kind kind = Kind::kAny;
  double lo = 0.0, hi = 0.0;
  std::string note;  ///< appended to the "in [lo, hi]" message (units, "0 = auto")
  bool lo_open = false;  ///< kIn: (lo, hi] instead of [lo, hi]

  static NumberRule of(Kind k) {
    NumberRule r;
    r.kind = k;
    return r;
  }
  static NumberRule any() { return {}; }
  /// > 0 and <= the stated input limit (scenario/input_limits.hpp).
  static NumberRule positive() { return of(Kind::kPositive); }
  /// >= 0 and <= the stated input limit.
  static NumberRule non_negative() { return of(Kind::kNonNegative); }
  static NumberRule in(double lo, double hi, std::string note = "") { return {Kind::kIn, lo, hi, std::move(note)}; }
  /// In (lo, hi].
  static NumberRule above_up_to(double lo, double hi, std::string note = "") {
    return {Kind::kIn, lo, hi, std::move(note), true};
  }
  /// A body or wall length: in [kMinLength, kWorldExtent] m.
  static NumberRule length() { return of(Kind::kLength); }
  /// |x| <= the stated input limit.
  static NumberRule magnitude() { return of(Kind::kMagnitude); }

  std::string text() const;
  /// Fails through `r` (naming the key and the value) when x breaks the rule.
  void check(JsonReader& r, const std::string& key, double x) const;
};

/// `x` as the loader prints it in messages ("1e+06", "0.5").
std::string format_number(double x);

template <class Def>
struct KeyRow {
  KeyDoc doc;  ///< doc.key is relative to the table's section
  std::function<void(JsonReader&, Def&)> read;
  std::function<std::string(const Def&)> show;  ///< the default as printed, from a default Def
  std::function<bool(const Def&)> when;         ///< empty: always read; false: the key must be absent
};

/// The rows of one JSON object ("" = the document's root).
template <class Def>
struct KeyTable {
  std::string section;
  std::vector<KeyRow<Def>> rows;
};

namespace key_detail {
inline std::string dump(const nlohmann::json& j) { return short_json(j); }
}  // namespace key_detail

// --- row builders: one per kind of key; each takes the Def member the key binds to ---

template <class Def>
KeyRow<Def> number_key(std::string key, double Def::*m, NumberRule rule, std::string unit, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "number", "", rule.text(), std::move(unit), std::move(meaning), ""};
  row.read = [key, m, rule](JsonReader& r, Def& d) {
    d.*m = r.number(key, d.*m);
    rule.check(r, key, d.*m);
  };
  row.show = [m](const Def& d) { return key_detail::dump(d.*m); };
  return row;
}

/// A number that must be given (no default).
template <class Def>
KeyRow<Def> required_number_key(std::string key, double Def::*m, NumberRule rule, std::string unit, std::string meaning) {
  KeyRow<Def> row = number_key<Def>(key, m, rule, std::move(unit), std::move(meaning));
  row.read = [key, m, rule](JsonReader& r, Def& d) {
    d.*m = r.number_required(key);
    rule.check(r, key, d.*m);
  };
  row.show = [](const Def&) { return std::string("required"); };
  return row;
}

/// A number whose absence means "auto": the component that owns it resolves std::nullopt.
template <class Def>
KeyRow<Def> auto_number_key(std::string key, std::optional<double> Def::*m, NumberRule rule, std::string unit,
                            std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "number", "", rule.text(), std::move(unit), std::move(meaning), ""};
  row.read = [key, m, rule](JsonReader& r, Def& d) {
    if (!r.has(key)) {
      r.raw(key);
      return;  // auto: left out of the resolved document too, so a reload resolves it the same way
    }
    d.*m = r.number(key, 0.0);
    rule.check(r, key, *(d.*m));
  };
  row.show = [m](const Def& d) { return (d.*m) ? key_detail::dump(*(d.*m)) : std::string("auto"); };
  return row;
}

template <class Def, class Int>
KeyRow<Def> integer_key(std::string key, Int Def::*m, long lo, long hi, std::string unit, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "integer", "", "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", std::move(unit),
             std::move(meaning), ""};
  row.read = [key, m, lo, hi](JsonReader& r, Def& d) {
    d.*m = static_cast<Int>(r.integer(key, static_cast<long>(d.*m), lo, hi));
  };
  row.show = [m](const Def& d) { return key_detail::dump(d.*m); };
  return row;
}

template <class Def>
KeyRow<Def> seed_key(std::string key, std::uint64_t Def::*m, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "seed", "", "an integer in [0, 18446744073709551615]", "", std::move(meaning), ""};
  row.read = [key, m](JsonReader& r, Def& d) { d.*m = r.seed(key, d.*m); };
  row.show = [m](const Def& d) { return key_detail::dump(d.*m); };
  return row;
}

template <class Def>
KeyRow<Def> bool_key(std::string key, bool Def::*m, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "boolean", "", "", "", std::move(meaning), ""};
  row.read = [key, m](JsonReader& r, Def& d) { d.*m = r.boolean(key, d.*m); };
  row.show = [m](const Def& d) { return key_detail::dump(d.*m); };
  return row;
}

/// A boolean whose absence means "auto" (resolved by the component that owns it).
template <class Def>
KeyRow<Def> auto_bool_key(std::string key, std::optional<bool> Def::*m, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "boolean", "", "", "", std::move(meaning), ""};
  row.read = [key, m](JsonReader& r, Def& d) {
    if (!r.has(key)) {
      r.raw(key);
      return;
    }
    d.*m = r.boolean(key, false);
  };
  row.show = [m](const Def& d) { return (d.*m) ? key_detail::dump(*(d.*m)) : std::string("auto"); };
  return row;
}

template <class Def>
KeyRow<Def> string_key(std::string key, std::string Def::*m, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "string", "", "", "", std::move(meaning), ""};
  row.read = [key, m](JsonReader& r, Def& d) { d.*m = r.string(key, d.*m); };
  row.show = [m](const Def& d) { return key_detail::dump(d.*m); };
  return row;
}

std::string choices_text(const std::vector<std::string>& names);

/// One of a fixed list of names, each standing for a value of the member (an enum, or the name itself).
template <class Def, class T>
KeyRow<Def> choice_key(std::string key, T Def::*m, std::vector<std::pair<std::string, T>> choices, std::string meaning) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.push_back(c.first);
  KeyRow<Def> row;
  row.doc = {key, "string", "", choices_text(names), "", std::move(meaning), ""};
  auto name_of = [choices](const T& v) {
    for (const auto& c : choices)
      if (c.second == v) return c.first;
    return choices.front().first;
  };
  row.read = [key, m, choices, names, name_of](JsonReader& r, Def& d) {
    const std::string got = r.choice(key, name_of(d.*m), names);
    for (const auto& c : choices)
      if (c.first == got) d.*m = c.second;
  };
  row.show = [m, name_of](const Def& d) { return key_detail::dump(name_of(d.*m)); };
  return row;
}

/// [x, y] in metres, inside the world extent.
template <class Def>
KeyRow<Def> point_key(std::string key, Vec2 Def::*m, std::string meaning);

/// A key whose value has its own structure (a matrix, a list of states): `read` validates it whole.
template <class Def>
KeyRow<Def> custom_key(KeyDoc doc, std::type_identity_t<std::function<void(JsonReader&, Def&)>> read,
                       std::string shown_default) {
  KeyRow<Def> row;
  row.doc = std::move(doc);
  row.read = std::move(read);
  row.show = [shown_default](const Def&) { return shown_default; };
  return row;
}

/// A row whose default is printed by `show` from the Def (for structured values).
template <class Def>
KeyRow<Def> shown_as(KeyRow<Def> row, std::type_identity_t<std::function<std::string(const Def&)>> show) {
  row.show = std::move(show);
  return row;
}

/// Limits a row to when `when(def)` holds (read after the rows before it); `applies` says when in words.
template <class Def>
KeyRow<Def> only_when(KeyRow<Def> row, std::string applies, std::type_identity_t<std::function<bool(const Def&)>> when) {
  row.doc.applies = std::move(applies);
  row.when = std::move(when);
  return row;
}

// --- reading ---

/// Reads every row of `table` from `r` into `def`, in table order. A row whose `when` is false must be
/// absent ("applies only when ..."). Does not call finish(): the caller may read more keys first.
template <class Def>
void read_rows(JsonReader& r, const KeyTable<Def>& table, Def& def) {
  for (const KeyRow<Def>& row : table.rows) {
    if (row.when && !row.when(def)) {
      if (const auto* v = r.raw(row.doc.key)) r.fail(row.doc.key, *v, "applies only when " + row.doc.applies);
      continue;
    }
    row.read(r, def);
  }
}

/// How a section behaves when its object is absent.
enum class SectionPresence {
  kOptional,  ///< absent: every row takes its default, and the defaults are written to the resolved document
  kRequired,  ///< absent: an error (`required_rule` says what it must hold)
};

/// Reads the object `parent[table.section's last part]` through `table` (absent: as if empty), then
/// `more(reader, def)` for its sub-sections and structured keys, rejects unknown keys and writes the
/// resolved object back into `parent.resolved()`.
template <class Def>
void read_section(JsonReader& parent, const std::string& name, const KeyTable<Def>& table, Def& def,
                  SectionPresence presence = SectionPresence::kOptional, const std::string& required_rule = "",
                  const std::type_identity_t<std::function<void(JsonReader&, Def&)>>& more = {}) {
  static const nlohmann::json kEmpty = nlohmann::json::object();
  std::optional<JsonReader> given = parent.object(name);
  if (!given && presence == SectionPresence::kRequired) parent.fail_rule(required_rule);
  JsonReader absent(kEmpty, parent.key_path(name), parent.file());
  JsonReader& r = given ? *given : absent;
  read_rows(r, table, def);
  if (more) more(r, def);
  r.finish();
  parent.resolved()[name] = r.resolved();
}

/// Reads `parent[name]` through `table` only when it is given (a section whose presence means "on", like
/// world.arena or agents.random); returns whether it was.
template <class Def>
bool read_present_section(JsonReader& parent, const std::string& name, const KeyTable<Def>& table, Def& def) {
  std::optional<JsonReader> r = parent.object(name);
  if (!r) return false;
  read_rows(*r, table, def);
  r->finish();
  parent.resolved()[name] = r->resolved();
  return true;
}

/// The docs of a table's rows with full dotted keys and the defaults a default-constructed `def` holds.
template <class Def>
std::vector<KeyDoc> describe(const KeyTable<Def>& table, const Def& def = Def{}) {
  std::vector<KeyDoc> out;
  for (const KeyRow<Def>& row : table.rows) {
    KeyDoc d = row.doc;
    d.key = table.section.empty() ? d.key : table.section + "." + d.key;
    d.def = row.show(def);
    out.push_back(std::move(d));
  }
  return out;
}

/// `v` as [x, y] finite float32 numbers (fails through `r` naming `key`).
Vec2 vec2_value(const nlohmann::json& v, JsonReader& r, const std::string& key);
/// Fails unless |x|, |y| <= kWorldExtent.
void check_in_world(JsonReader& r, const std::string& key, const nlohmann::json& value, const Vec2& p);

template <class Def>
KeyRow<Def> point_key(std::string key, Vec2 Def::*m, std::string meaning) {
  KeyRow<Def> row;
  row.doc = {key, "[x, y]", "", "inside the world extent", "m", std::move(meaning), ""};
  row.read = [key, m](JsonReader& r, Def& d) {
    if (const auto* v = r.raw(key)) {
      d.*m = vec2_value(*v, r, key);
      check_in_world(r, key, *v, d.*m);
    } else {
      r.resolved()[key] = {(d.*m).x(), (d.*m).y()};
    }
  };
  row.show = [m](const Def& d) { return key_detail::dump(nlohmann::json{(d.*m).x(), (d.*m).y()}); };
  return row;
}

}  // namespace flockbox
