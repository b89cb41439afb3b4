#pragma once
// The benchmark scenes, defined once and shared by bench/bench_step.cpp, the tests
// (tests/scenario/test_bench_scenes.cpp) and demos: n agents in velocity mode on J = −‖p − c‖²
// (H = I, source at the centre of the square, so μ_ij = 2‖p_i − p_j‖), a dynamic graph with r = 2 (metric range 1 m), orientation-based
// followers, random connected initial states ("agents.random") in a square whose side grows with
// √n so that the mean degree is ≈ 6 (hard-core spacing tuned for a mean degree ≈ 6; see bench_scenes.cpp), dt = 0.01 s.
#include <string>

#include <nlohmann/json.hpp>

namespace flockbox {

/// Scenario document for `n` ≥ 2 agents with safety.filter = `filter` ("off", "paper" or "flockbox").
/// Throws std::invalid_argument for n < 2 or an unknown filter name. `steps` defaults to 1000.
nlohmann::json bench_scene(int n, const std::string& filter, long steps = 1000);

/// The communication range r (gradient units) and the region side (m) bench_scene uses for n.
double bench_scene_range();
double bench_scene_side(int n);

}  // namespace flockbox
