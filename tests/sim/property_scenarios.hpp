#pragma once
// Seeded random scenario documents for the property tests of Theorem thm:connectivity
// (tests/sim/test_safety_properties.cpp). Header-only: every draw comes from flockbox::Rng with the
// case seed, so a (law, seed) pair always gives the same JSON document, on every platform.
//
// What varies per seed: n ∈ [5, 30]; the quadratic field J = −(p−c)ᵀH(p−c) with H anisotropic
// (eigenvalues λ₁ ∈ [0.5, 1.5], λ₂/λ₁ ∈ [0.35, 0.9]) and rotated (rotation_deg ∈ [0, 180)), source c
// near the origin; agent radius; the band d_r < d* < r; leader and follower gains; actuation
// (velocity for even seeds, force for odd ones); random initial states ("agents.random": the loader
// grows a connected cluster with a leader neighbour and every edge inside the band).
//
// The radius rule holds by construction: d_r = 2·radius·A·f with A = 2 λ_max(H) and f ∈ [1.1, 1.6],
// so μ_ij > d_r implies no body contact (docs/safety.md, check_radius_rule).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "core/random.hpp"

namespace flockbox::test {

enum class PropertyLaw { kOrientationFree, kOrientationBased };

inline const char* law_name(PropertyLaw law) {
  return law == PropertyLaw::kOrientationFree ? "orientation_free" : "orientation_based";
}

/// Parameters drawn for one case (kept next to the document for messages).
struct PropertyCase {
  nlohmann::json doc;
  int n = 0;
  double lambda_max = 0.0, lambda_min = 0.0, rotation_deg = 0.0;
  double radius = 0.0, d_r = 0.0, d_star = 0.0, r = 0.0;
  bool force = false;
};

/// One seeded random scenario. `filter` is "off", "paper" or "flockbox"; `steps` at dt = 0.01 s.
/// The draws do not depend on `filter`, so the same seed gives the same model under every filter
/// ("paper" and "flockbox" also give the same initial states: the loader's generator only asks
/// whether some filter is on).
inline PropertyCase property_case(PropertyLaw law, std::uint64_t seed, const std::string& filter, long steps) {
  Rng rng(0xF10CB0C5ull ^ (seed * 0x9E3779B97F4A7C15ull) ^ (law == PropertyLaw::kOrientationFree ? 0x0Full : 0xB0ull));
  PropertyCase c;
  c.n = 5 + static_cast<int>(rng.index(26));  // 5..30
  const double l1 = rng.uniform(0.5, 1.5);
  const double l2 = l1 * rng.uniform(0.35, 0.9);
  c.lambda_max = l1;
  c.lambda_min = l2;
  c.rotation_deg = rng.uniform(0.0, 180.0);
  const double A = 2.0 * l1;  // curvature_upper of the quadratic field
  const double B = 2.0 * l2;
  c.radius = rng.uniform(0.05, 0.12);
  c.d_r = 2.0 * c.radius * A * rng.uniform(1.1, 1.6);
  c.d_star = c.d_r * rng.uniform(2.0, 3.0);
  c.r = c.d_star * rng.uniform(1.5, 2.5);
  c.force = (seed % 2) == 1;

  // Region: a square whose side grows with sqrt(n), centred 3–7 m from the source, so that the
  // leader has somewhere to go. Metric edge range is between r/A and r/B.
  const double side = std::max(1.5, 0.9 * std::sqrt(static_cast<double>(c.n)) * c.r / std::sqrt(A * B));
  const double ang = rng.uniform(-std::numbers::pi, std::numbers::pi);
  const double dist = rng.uniform(3.0, 7.0);
  const double cx = dist * std::cos(ang), cy = dist * std::sin(ang);
  const double src_x = rng.uniform(-0.5, 0.5), src_y = rng.uniform(-0.5, 0.5);

  nlohmann::json d;
  d["name"] = std::string("prop_") + law_name(law) + "_" + filter + "_" + std::to_string(seed);
  d["seed"] = seed;
  d["dt"] = 0.01;
  d["steps"] = steps;
  d["field"] = {{"type", "quadratic"},
                {"eigenvalues", {l1, l2}},
                {"rotation_deg", c.rotation_deg},
                {"center", {src_x, src_y}}};
  d["agents"] = {{"count", c.n},
                 {"leader", static_cast<int>(rng.index(static_cast<std::uint64_t>(c.n)))},
                 {"radius", c.radius},
                 {"density", 1.0},
                 {"random",
                  {{"region", {cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2}},
                   {"min_gap", rng.uniform(0.02, 0.2)}}}};
  d["leader"] = {{"k_v", rng.uniform(0.2, 0.6)}, {"k_omega", rng.uniform(0.5, 1.5)}};
  if (law == PropertyLaw::kOrientationFree)
    d["followers"] = {{"law", "orientation_free"},
                      {"d_star", c.d_star},
                      {"K_f", rng.uniform(1.0, 5.0)},
                      {"d_o", rng.uniform(0.05, 0.2)}};
  else
    d["followers"] = {{"law", "orientation_based"},
                      {"d_star", c.d_star},
                      {"k_fv", rng.uniform(0.2, 1.0)},
                      {"k_fomega", rng.uniform(0.5, 2.0)}};
  d["graph"] = {{"type", "dynamic"}, {"r", c.r}};
  d["safety"] = {{"filter", filter}, {"d_r", c.d_r},         {"epsilon", 0.1},    {"gamma_ref", 1.0},
                 {"a_min", -2.0},    {"a_max", 2.0},         {"omega_min", -3.0}, {"omega_max", 3.0}};
  d["actuation"] = {{"mode", c.force ? "force" : "velocity"}, {"k_a", 5.0}};
  c.doc = std::move(d);
  return c;
}

}  // namespace flockbox::test
