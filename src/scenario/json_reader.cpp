#include "scenario/json_reader.hpp"

#include "scenario/seed.hpp"

#include <cmath>
#include <sstream>

namespace flockbox {

std::string short_json(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

JsonReader::JsonReader(const nlohmann::json& obj, std::string path, std::string file)
    : obj_(&obj), path_(std::move(path)), file_(std::move(file)) {
  if (!obj.is_object())
    throw ScenarioError(file_ + ": key '" + (path_.empty() ? "<root>" : path_) + "' = " + short_json(obj) +
                        ": must be an object");
}

std::string JsonReader::key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void JsonReader::fail(const std::string& key, const nlohmann::json& value, const std::string& rule) const {
  throw ScenarioError(file_ + ": key '" + key_path(key) + "' = " + short_json(value) + ": " + rule);
}

void JsonReader::fail_rule(const std::string& rule) const { throw ScenarioError(file_ + ": " + rule); }

bool JsonReader::has(const std::string& key) const { return obj_->contains(key) && !(*obj_)[key].is_null(); }

const nlohmann::json* JsonReader::raw(const std::string& key) {
  used_.insert(key);
  if (!has(key)) return nullptr;
  resolved_[key] = (*obj_)[key];
  return &(*obj_)[key];
}

double JsonReader::number(const std::string& key, double def) {
  used_.insert(key);
  if (obj_->contains(key) && (*obj_)[key].is_null())  // null is not "the default": leave the key out for that
    fail(key, nullptr, "must be a number, not null (leave the key out for the default)");
  if (!has(key)) {
    resolved_[key] = def;
    return def;
  }
  const auto& v = (*obj_)[key];
  if (!v.is_number()) fail(key, v, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(key, v, "must be finite");
  if (std::abs(x) > kFloat32Max) fail(key, v, "must be within Box2D's float32 range |x| <= 3.4e38");
  resolved_[key] = v;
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
  used_.insert(key);
  if (!has(key)) {
    resolved_[key] = def;
    return def;
  }
  const auto& v = (*obj_)[key];
  const bool integral = v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                                  std::floor(v.get<double>()) == v.get<double>());
  if (!integral) fail(key, v, "must be an integer");
  const auto x = integer_in_range(v, lo, hi);
  if (!x) fail(key, v, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  resolved_[key] = v;
  return *x;
}

std::uint64_t JsonReader::seed(const std::string& key, std::uint64_t def) {
  used_.insert(key);
  if (!has(key)) {
    resolved_[key] = def;
    return def;
  }
  const auto& v = (*obj_)[key];
  if (const auto s = seed_from_json(v)) {
    resolved_[key] = v;
    return *s;
  }
  fail(key, v, kSeedRule);
}

bool JsonReader::boolean(const std::string& key, bool def) {
  used_.insert(key);
  if (!has(key)) {
    resolved_[key] = def;
    return def;
  }
  const auto& v = (*obj_)[key];
  if (!v.is_boolean()) fail(key, v, "must be true or false");
  resolved_[key] = v;
  return v.get<bool>();
}

std::string JsonReader::string(const std::string& key, const std::string& def) {
  used_.insert(key);
  if (!has(key)) {
    resolved_[key] = def;
    return def;
  }
  const auto& v = (*obj_)[key];
  if (!v.is_string()) fail(key, v, "must be a string");
  resolved_[key] = v;
  return v.get<std::string>();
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
  used_.insert(key);
  if (!has(key)) return std::nullopt;
  const auto& v = (*obj_)[key];
  if (!v.is_object()) fail(key, v, "must be an object");
  return JsonReader(v, key_path(key), file_);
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
