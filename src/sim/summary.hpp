#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flockbox {
class Simulation;
/// summary.json (keys documented in docs/outputs.md).
nlohmann::json make_summary(const Simulation& sim, const std::vector<std::string>& warnings);
/// The one-screen text summary printed at the end of `flockbox run`.
std::string format_summary(const nlohmann::json& summary);
}  // namespace flockbox
