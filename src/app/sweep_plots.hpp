#pragma once
#include <filesystem>
#include <vector>
#include <string>

namespace flockbox {
/// plots/success_rate.png and plots/collision_rate.png of a finished sweep folder: rate against the
/// first numeric axis, one line per combination of the other axes, dashed lines at the 95 % Wilson
/// interval. Returns the files written (none when no axis is numeric).
std::vector<std::string> write_sweep_plots(const std::filesystem::path& out);
}  // namespace flockbox
