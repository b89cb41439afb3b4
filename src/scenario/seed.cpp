#include "scenario/seed.hpp"

#include <charconv>

#include "scenario/scenario_error.hpp"

namespace flockbox {

std::optional<std::uint64_t> seed_from_json(const nlohmann::json& v) {
  // nlohmann keeps integers up to 2^64 - 1 exact; 2^64 and beyond arrive as floats, refused here.
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0) return static_cast<std::uint64_t>(v.get<std::int64_t>());
  return std::nullopt;
}

std::optional<std::uint64_t> seed_from_text(std::string_view text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string_view::npos) return std::nullopt;
  std::uint64_t x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;  // out of range
  return x;
}

std::uint64_t parse_seed_text(std::string_view text, const std::string& what) {
  if (const auto s = seed_from_text(text)) return *s;
  throw ScenarioError(what + " = \"" + std::string(text) + "\": " + kSeedRule);
}

}  // namespace flockbox
