#include "scenario/bench_scenes.hpp"

#include "safety/safety_filter_registry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace flockbox {
namespace {
constexpr double kRange = 2.0;         // r (signal/m); H = I gives the metric range r/2 = 1 m
constexpr double kMeanDegree = 6.0;
constexpr double kRadius = 0.05;       // m; radius rule needs d_r ≥ 2·radius·A = 0.2
// The loader grows the cluster from random anchors, so its density is set by the hard-core
// spacing 2·radius + min_gap, not by the region: a random packing at spacing D saturates near
// ρ ≈ 0.7/D², and degree 6 at metric range 1 m needs ρ = 6/π ≈ 1.9 /m², i.e. D ≈ 0.6 m. The value
// below is tuned on the measured mean degree (test_bench_scenes prints it).
constexpr double kMinGap = 0.4;        // m
// The region only bounds the spread: 1.3 × the side that holds n agents at density 6/π.
constexpr double kRegionSlack = 1.3;
}  // namespace

double bench_scene_range() { return kRange; }

double bench_scene_side(int n) {
  const double metric_range = kRange / 2.0;
  return kRegionSlack * std::sqrt(static_cast<double>(n) * std::numbers::pi * metric_range * metric_range / kMeanDegree);
}

nlohmann::json bench_scene(int n, const std::string& filter, long steps) {
  if (n < 2) throw std::invalid_argument("bench_scene: n = " + std::to_string(n) + " < 2");
  if (!is_safety_filter(filter)) throw std::invalid_argument("bench_scene: filter '" + filter + "' is not a registered filter");
  const double side = bench_scene_side(n);
  // The square is centred on the source, so |∇J| ≤ √2·side everywhere; the leader's gains shrink with
  // the side so that its unfiltered command (v = k_v⟨o, ∇J⟩, ω = −k_ω⟨o, ∇J⊥⟩) stays ≲ 2 m/s and
  // ≲ 30 rad/s at any start (the world holds |ω| dt > π/2 at Box2D's cap, and a 60 m/s leader is no benchmark).
  const double x0 = -side / 2, y0 = -side / 2;
  const double k_v = std::min(0.3, 1.5 / side), k_omega = std::min(1.0, 20.0 / side);
  nlohmann::json d;
  d["name"] = "bench_" + std::to_string(n) + "_" + filter;
  d["description"] = "benchmark scene: " + std::to_string(n) + " agents, velocity mode, mean degree ~6, filter " + filter;
  d["seed"] = 1;
  d["dt"] = 0.01;
  d["steps"] = steps;
  d["record_every"] = 10;
  d["field"] = {{"type", "quadratic"}, {"eigenvalues", {1.0, 1.0}}, {"rotation_deg", 0.0}, {"center", {0.0, 0.0}}};
  d["agents"] = {{"count", n},
                 {"leader", 0},
                 {"radius", kRadius},
                 {"density", 1.0},
                 {"random", {{"region", {x0, y0, x0 + side, y0 + side}}, {"min_gap", kMinGap}, {"max_attempts", 100 * n + 200000}}}};
  d["leader"] = {{"k_v", k_v}, {"k_omega", k_omega}};
  d["followers"] = {{"law", "orientation_based"}, {"d_star", 1.0}, {"k_fv", 0.5}, {"k_fomega", 2.0}};
  d["graph"] = {{"type", "dynamic"}, {"r", kRange}};
  d["safety"] = {{"filter", filter}, {"d_r", 0.25},       {"epsilon", 0.1},    {"gamma_ref", 1.0},
                 {"a_min", -2.0},    {"a_max", 2.0},      {"omega_min", -3.0}, {"omega_max", 3.0}};
  d["actuation"] = {{"mode", "velocity"}, {"k_a", 5.0}};
  return d;
}

}  // namespace flockbox
