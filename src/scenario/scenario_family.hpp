#pragma once
// Scenario families (assets/families/*.json; keys in docs/mission.md): a family is a seeded generator
// of whole scenarios — n, flocking law, actuation, field (rotated anisotropic quadratic or log-cosh
// with random ridges), source placement, band constants that satisfy the radius rule, an optional
// clutter layer between start and source. family_scenario() emits an ordinary scenario document,
// which then goes through the normal loader, so every generated scenario is validated like a file.
// The same family and seed always give the same document, whatever the filter (the filter is set
// afterwards by the caller: every filter starts from the same initial state).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flockbox {

/// A closed interval [lo, hi] to draw from uniformly (lo == hi: a constant).
struct DrawRange {
  double lo = 0.0, hi = 0.0;
};

struct FamilyClutterDef {
  /// "forest" or "uniform" (a clutter square), "trap" (a U or L of walls across the way, opening toward the
  /// start), "doorway" (a wall across the way with one gap) or "double_doorway" (two such walls `spacing` m
  /// apart, their gaps offset to opposite sides: an S-shaped route); the last three are world.clutter
  /// "corridor" walls.
  std::string type = "forest";
  DrawRange density{0.03, 0.03};  ///< covered fraction of the clutter square
  DrawRange radius{0.1, 0.25};    ///< m, obstacle radius / half extent
  double min_gap = 0.8;           ///< m, surface gap between obstacles
  DrawRange extent{0.4, 0.4};     ///< side of the clutter square / start–source distance
  // trap, doorway: walls perpendicular to the start–source line
  std::vector<std::string> shapes{"U"};  ///< trap: "U" (base + two arms) or "L" (base + one arm)
  DrawRange at{0.55, 0.55};       ///< wall (trap: base) position along the line / source distance
  DrawRange width{3.0, 3.0};      ///< m: trap base length, doorway gap width
  DrawRange depth{1.5, 1.5};      ///< m: trap arm length (toward the start)
  DrawRange length{12.0, 12.0};   ///< m: doorway wall length
  DrawRange offset{0.0, 0.0};     ///< trap centre / doorway gap off the line, fraction of width (signed)
  DrawRange spacing{2.0, 2.0};    ///< m: double_doorway, the second wall's distance beyond the first
  double thickness = 0.3;         ///< m, wall thickness
};

struct FamilyDef {
  std::string name;
  std::string description;
  int n_lo = 5, n_hi = 5;                  ///< agents (leader included)
  std::vector<std::string> laws{"orientation_based"};
  std::vector<std::string> actuations{"velocity"};
  std::string field = "quadratic";         ///< "quadratic" or "log_cosh"
  DrawRange lambda_max{1.0, 1.0};          ///< λ_max(H) (signal/m²)
  DrawRange spread{1.0, 1.0};              ///< λ_max / λ_min ≥ 1
  DrawRange rotation_deg{0.0, 180.0};
  int ridges_lo = 2, ridges_hi = 2;        ///< log_cosh: number of ridge terms
  DrawRange ridge_weight{0.5, 1.0};        ///< log_cosh: ‖w_k‖ (signal/m)
  DrawRange ridge_scale{0.5, 2.0};         ///< log_cosh: s_k (signal)
  DrawRange beta{0.5, 0.5};                ///< log_cosh: β
  DrawRange source_distance{6.0, 10.0};    ///< m, from the start centre
  DrawRange source_bearing_deg{0.0, 360.0};
  DrawRange d_r{0.5, 0.5};                 ///< signal/m; raised per draw to the radius rule's 2·radius·A
  DrawRange c1{2.0, 2.0};                  ///< d* = c1·d_r, c1 > 1
  DrawRange c2{2.0, 2.0};                  ///< r = c2·d*, c2 > 1
  double agent_radius = 0.1;               ///< m
  double start_min_gap = 0.2;              ///< m, surface gap between start bodies
  double start_side_factor = 0.9;          ///< start square side = max(1.5, f·√n·r/√(A·B)) m
  DrawRange k_v{0.3, 0.3}, k_omega{1.0, 1.0};      ///< leader (eq:SS)
  DrawRange K_f{5.0, 5.0}, d_o{0.1, 0.1};          ///< orientation-free followers
  DrawRange k_fv{0.1, 0.1}, k_fomega{0.2, 0.2};    ///< orientation-based followers
  std::optional<FamilyClutterDef> clutter;
  // Sensing and radio axes (issue: sensors and radios); drawn after every other axis, so files without
  // them draw the same scenarios as before. Noise bounds are fractions of the drawn d_r.
  DrawRange noise_bound{0.0, 0.0};         ///< ε / d_r (sensing.noise_bound)
  DrawRange bias_bound{0.0, 0.0};          ///< β / d_r (sensing.bias_bound)
  DrawRange noise_std{0.0, 0.0};           ///< σ / d_r (sensing.noise_std)
  DrawRange hessian_noise{0.0, 0.0};       ///< η (sensing.hessian_noise)
  int delay_lo = 0, delay_hi = 0;          ///< comm.delay_steps
  int jitter_lo = 0, jitter_hi = 0;        ///< comm.delay_jitter_steps
  DrawRange loss{0.0, 0.0};                ///< mean message loss
  DrawRange burst_length{0.0, 0.0};        ///< mean burst length (steps); 0 = iid loss, ≥ 1 = Gilbert–Elliott
  double duration = 40.0;                  ///< s
  double dt = 0.01;                        ///< s
  nlohmann::json overrides = nlohmann::json::object();  ///< {"dotted.key": value}, applied last
  /// "level": {"axis", "value"}: where the family sits on a robustness axis (eval's plots/robustness.png
  /// draws success and violation rates against `value`, one panel per axis). Empty axis: none.
  std::string level_axis;
  double level_value = 0.0;
};

struct FamilySet {
  std::string name;
  std::string description;
  std::string source;                      ///< file (messages)
  std::vector<std::uint64_t> seeds;        ///< default seeds
  std::vector<std::string> filters;        ///< default filters
  std::vector<FamilyDef> families;
};

/// Parses and validates a family file; any problem throws ScenarioError with one line naming the
/// file, the key, the value and the rule (unknown keys, bad ranges, a band that breaks the radius
/// rule, a family whose first generated scenario the loader refuses).
FamilySet parse_families(const nlohmann::ordered_json& doc, const std::string& source);
FamilySet load_families(const std::string& path);

/// The scenario document of one family and seed, safety.filter = "off" (set it afterwards).
nlohmann::json family_scenario(const FamilyDef& family, std::uint64_t seed);

/// FNV-1a of the document's compact dump (tests pin it).
std::uint64_t scenario_hash(const nlohmann::json& doc);

/// "1-50", "3", "1,4,9" or "1-5,10" → seeds (distinct, ascending as given); throws ScenarioError.
std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& what);

}  // namespace flockbox
