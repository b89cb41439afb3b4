#include "scenario/json_reader.hpp"

#include "scenario/seed.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace flockbox {

std::string short_json(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string short_number(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

JsonReader::JsonReader(const nlohmann::json& obj, std::string path, std::string file)
    : JsonReader(obj, std::move(path), std::move(file), kScenarioDialect) {}

JsonReader::JsonReader(const nlohmann::json& obj, std::string path, std::string file, JsonDialect dialect)
    : obj_(&obj), path_(std::move(path)), file_(std::move(file)), dialect_(dialect) {
  if (!obj.is_object()) fail_key(file_, path_.empty() ? "<root>" : path_, obj, "must be an object");
}

std::string JsonReader::key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void fail_key(const std::string& file, const std::string& key, const nlohmann::json& value, const std::string& rule) {
  throw ScenarioError(file + ": key '" + key + "' = " + short_json(value) + ": " + rule);
}

void JsonReader::fail(const std::string& key, const nlohmann::json& value, const std::string& rule) const {
  fail_key(file_, key_path(key), value, rule);
}

void JsonReader::fail_rule(const std::string& rule) const { throw ScenarioError(file_ + ": " + rule); }

bool JsonReader::has(const std::string& key) const { return obj_->contains(key) && !(*obj_)[key].is_null(); }

const nlohmann::json* JsonReader::given(const std::string& key) {
  used_.insert(key);
  const auto it = obj_->find(key);
  if (it == obj_->end()) return nullptr;
  // Scenario files: a null is never "the default" (--set seed=null once ran seed 1): leave the key out.
  if (it->is_null() && dialect_.nulls == JsonNulls::kNumbersRefused)
    fail(key, nullptr, "must not be null (leave the key out for the default)");
  if (it->is_null() && dialect_.nulls != JsonNulls::kRefused) return nullptr;
  return &*it;
}

const nlohmann::json* JsonReader::typed(const std::string& key, const nlohmann::json& def) {
  const nlohmann::json* v = given(key);
  resolved_[key] = v ? *v : def;
  return v;
}

const nlohmann::json* JsonReader::raw(const std::string& key) {
  const nlohmann::json* v = given(key);
  if (v) resolved_[key] = *v;
  return v;
}

double JsonReader::number(const std::string& key, double def) {
  // Scenario files: null is not "the default": leave the key out for that.
  if (dialect_.nulls == JsonNulls::kNumbersRefused && obj_->contains(key) && (*obj_)[key].is_null())
    fail(key, nullptr, "must be a number, not null (leave the key out for the default)");
  const nlohmann::json* p = typed(key, def);
  if (!p) return def;
  const auto& v = *p;
  if (!v.is_number()) fail(key, v, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(key, v, "must be finite");
  if (std::abs(x) > kFloat32Max) fail(key, v, "must be within Box2D's float32 range |x| <= 3.4e38");
  return x;
}

double JsonReader::number_in(const std::string& key, double def, double lo, double hi, const std::string& unit) {
  const double x = number(key, def);
  if (!(x >= lo && x <= hi)) {
    std::ostringstream rule;
    rule << "must be in [" << lo << ", " << hi << "]" << (unit.empty() ? "" : " " + unit);
    fail(key, (*obj_)[key], rule.str());
  }
  return x;
}

double JsonReader::number_required(const std::string& key) {
  if (!has(key)) fail_rule("key '" + key_path(key) + "' is required");
  return number(key, 0.0);
}

std::optional<long> integer_in_range(const nlohmann::json& v, long lo, long hi) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi) || (lo > 0 && u < static_cast<std::uint64_t>(lo))) return std::nullopt;
    return static_cast<long>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < lo || i > hi) return std::nullopt;
    return static_cast<long>(i);
  }
  if (v.is_number_float()) {
    const double x = v.get<double>();
    // Compared as doubles first: a cast of 9.2e18 to long is undefined behaviour.
    if (!std::isfinite(x) || std::floor(x) != x || x < static_cast<double>(lo) || x > static_cast<double>(hi))
      return std::nullopt;
    return static_cast<long>(x);
  }
  return std::nullopt;
}

long JsonReader::integer(const std::string& key, long def, long lo, long hi) {
  const nlohmann::json* p = typed(key, def);
  if (!p) return def;
  const auto& v = *p;
  const bool integral = v.is_number_integer() || (dialect_.whole_floats_are_integers && v.is_number_float() &&
                                                  std::isfinite(v.get<double>()) &&
                                                  std::floor(v.get<double>()) == v.get<double>());
  if (!integral) fail(key, v, "must be an integer");
  const auto x = integer_in_range(v, lo, hi);
  if (!x) fail(key, v, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return *x;
}

std::uint64_t JsonReader::seed(const std::string& key, std::uint64_t def) {
  const nlohmann::json* p = typed(key, def);
  if (!p) return def;
  if (const auto s = seed_from_json(*p)) return *s;
  fail(key, *p, kSeedRule);
}

bool JsonReader::boolean(const std::string& key, bool def) {
  const nlohmann::json* p = typed(key, def);
  if (!p) return def;
  if (!p->is_boolean()) fail(key, *p, "must be true or false");
  return p->get<bool>();
}

std::string JsonReader::string(const std::string& key, const std::string& def) {
  const nlohmann::json* p = typed(key, def);
  if (!p) return def;
  if (!p->is_string()) fail(key, *p, "must be a string");
  return p->get<std::string>();
}

std::string JsonReader::choice(const std::string& key, const std::string& def, const std::vector<std::string>& choices) {
  const std::string s = string(key, def);
  for (const auto& c : choices)
    if (c == s) return s;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
  fail(key, s, "must be one of " + list);
}

std::optional<JsonReader> JsonReader::object(const std::string& key) {
  const nlohmann::json* v = given(key);
  if (!v) return std::nullopt;
  if (!v->is_object()) fail(key, *v, "must be an object");
  return JsonReader(*v, key_path(key), file_, dialect_);
}

std::optional<std::vector<JsonReader>> JsonReader::objects(const std::string& key, const std::string& rule) {
  const nlohmann::json* v = given(key);
  if (!v) return std::nullopt;
  if (!v->is_array()) fail(key, *v, rule);
  std::vector<JsonReader> out;
  out.reserve(v->size());
  for (std::size_t i = 0; i < v->size(); ++i)
    out.emplace_back((*v)[i], key_path(key) + "[" + std::to_string(i) + "]", file_, dialect_);
  return out;
}

Vec2 JsonReader::vec2(const std::string& key, const Vec2& def) {
  const nlohmann::json* v = given(key);
  if (!v) return def;
  if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number())
    fail(key, *v, "must be [x, y] in metres");
  return {(*v)[0].get<double>(), (*v)[1].get<double>()};
}

Vec2 JsonReader::vec2(const std::string& key, const Vec2& def, double extent) {
  const Vec2 p = vec2(key, def);
  if (!(p.cwiseAbs().maxCoeff() <= extent)) {
    std::ostringstream rule;
    rule << "must lie in the world extent |x|, |y| <= " << extent << " m";
    fail(key, (*obj_)[key], rule.str());
  }
  return p;
}

std::optional<std::vector<std::uint64_t>> JsonReader::seed_list(const std::string& key, long max_count) {
  const nlohmann::json* v = given(key);
  if (!v) return std::nullopt;
  std::vector<std::uint64_t> out;
  if (v->is_array()) {
    std::set<std::uint64_t> seen;
    for (const auto& e : *v) {
      const auto seed = seed_from_json(e);
      if (!seed) fail(key, *v, "element " + short_json(e) + ": " + kSeedRule);
      if (!seen.insert(*seed).second) fail(key, *v, "seeds must be distinct");
      out.push_back(*seed);
    }
  } else if (v->is_object()) {
    JsonReader o(*v, key_path(key), file_, dialect_);
    if (!o.given("count")) o.fail_rule("key '" + o.key_path("count") + "' is required (how many seeds)");
    const auto count = static_cast<std::uint64_t>(o.integer("count", 1, 1, max_count));
    const std::uint64_t start = o.seed("start", 1);
    if (start > std::numeric_limits<std::uint64_t>::max() - (count - 1))
      o.fail("start", (*v)["start"], "start + count - 1 must be <= 2^64 - 1");
    o.finish();
    for (std::uint64_t k = 0; k < count; ++k) out.push_back(start + k);
  } else {
    fail(key, *v, "must be [seeds...] or {\"count\": N, \"start\": S}");
  }
  if (out.empty()) fail(key, *v, "needs at least one seed");
  return out;
}

void JsonReader::finish() const {
  for (auto it = obj_->begin(); it != obj_->end(); ++it) {
    if (!used_.count(it.key())) {
      std::string allowed;
      for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
      throw ScenarioError(file_ + ": unknown key '" + key_path(it.key()) + "' (allowed here: " + allowed + ")");
    }
  }
}

}  // namespace flockbox
