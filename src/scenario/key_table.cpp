#include "scenario/key_table.hpp"

#include <cmath>
#include <sstream>

#include "scenario/input_limits.hpp"

namespace flockbox {

std::string format_number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string choices_text(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& c : names) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
  return "one of " + list;
}

std::string NumberRule::text() const {
  const std::string limit = format_number(kMaxMagnitude);
  switch (kind) {
    case Kind::kAny: return "";
    case Kind::kPositive: return "> 0, <= " + limit;
    case Kind::kNonNegative: return ">= 0, <= " + limit;
    case Kind::kIn: return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + "]" + (note.empty() ? "" : " " + note);
    case Kind::kLength: return "in [" + format_number(kMinLength) + ", " + format_number(kWorldExtent) + "] m";
    case Kind::kMagnitude: return "|value| <= " + limit;
  }
  return "";
}

void NumberRule::check(JsonReader& r, const std::string& key, double x) const {
  // The value as given (5, not 5.0), or the default when the key is absent.
  const nlohmann::json* given = r.raw(key);
  const nlohmann::json shown = given ? *given : nlohmann::json(x);
  const std::string limit = format_number(kMaxMagnitude);
  switch (kind) {
    case Kind::kAny: return;
    case Kind::kPositive:
      if (!(x > 0)) r.fail(key, shown, "must be > 0");
      if (!(x <= kMaxMagnitude)) r.fail(key, shown, "must be <= " + limit + " (stated input limit)");
      return;
    case Kind::kNonNegative:
      if (!(x >= 0)) r.fail(key, shown, "must be >= 0");
      if (!(x <= kMaxMagnitude)) r.fail(key, shown, "must be <= " + limit + " (stated input limit)");
      return;
    case Kind::kIn:
      if (!((lo_open ? x > lo : x >= lo) && x <= hi)) r.fail(key, shown, "must be " + text());
      return;
    case Kind::kLength:
      if (!(x > 0)) r.fail(key, shown, "must be > 0");
      if (!(x >= kMinLength && x <= kWorldExtent)) r.fail(key, shown, "must be " + text());
      return;
    case Kind::kMagnitude:
      if (!(std::abs(x) <= kMaxMagnitude)) r.fail(key, shown, "must have |value| <= " + limit + " (stated input limit)");
      return;
  }
}

Vec2 vec2_value(const nlohmann::json& v, JsonReader& r, const std::string& key) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    r.fail(key, v, "must be [x, y] numbers");
  const Vec2 out(v[0].get<double>(), v[1].get<double>());
  if (!out.allFinite() || out.cwiseAbs().maxCoeff() > kFloat32Max)
    r.fail(key, v, "must be finite, within Box2D's float32 range |x| <= 3.4e38");
  return out;
}

void check_in_world(JsonReader& r, const std::string& key, const nlohmann::json& value, const Vec2& p) {
  if (!(p.cwiseAbs().maxCoeff() <= kWorldExtent))
    r.fail(key, value,
           "must lie in the world extent |x|, |y| <= " + format_number(kWorldExtent) + " m (Box2D float32 precision)");
}

}  // namespace flockbox
