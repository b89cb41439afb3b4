#pragma once
// The robustness figure of an eval (plots/robustness.png): for families that declare a "level" on an axis
// (assets/families/robustness.json: gradient noise, message delay, message loss), the success rate and the
// violation rate (judged on the true state) against the level, one line per filter with its 95 % Wilson
// interval as a shaded band; filters are dodged by 1.2 % of the axis span so that coinciding series stay
// visible. One column of panels per axis: success on top, violations below.
#include <filesystem>
#include <string>
#include <vector>

#include "app/eval_scorecard.hpp"

namespace flockbox {

struct FamilyLevel {
  std::string family;  ///< family name (ScorecardRow::family)
  std::string axis;    ///< axis label, e.g. "gradient noise eps / d_r"
  double value = 0.0;  ///< the family's level on it
};

/// One point of a curve: a level and the runs of every family at that level on the axis, pooled (two
/// families at one level are one point, not a vertical segment).
struct LevelPoint {
  double level = 0.0;
  long runs = 0;   ///< scored runs
  long count = 0;  ///< of them: successes (which = 0) or runs with a violation (which = 1)
};
/// The points of `filter` on `axis`, by increasing level.
std::vector<LevelPoint> robustness_points(const std::vector<ScorecardRow>& rows, const std::vector<FamilyLevel>& levels,
                                          const std::string& axis, const std::string& filter, int which);

/// Writes `out`/plots/robustness.png and returns its name; nothing (empty) when no family has a level.
std::string write_robustness_figure(const std::filesystem::path& out, const std::vector<ScorecardRow>& rows,
                                    const std::vector<FamilyLevel>& levels);

}  // namespace flockbox
