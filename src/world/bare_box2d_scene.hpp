#pragma once
// Benchmark baseline: the same Box2D bodies as World, stepped with nothing else (no listener,
// no queries). Each step re-sets every agent's velocity to v0·o(θ), ω = 0, mirroring what the
// velocity-mode simulation does per step, so its cost is ≈ Box2D alone.
#include <memory>
#include <span>

#include "core/math_types.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

class BareBox2dScene {
 public:
  /// Same validation and bodies as World (std::invalid_argument on bad defs).
  BareBox2dScene(const WorldDef& def, std::span<const AgentBodyDef> agents, std::span<const ObstacleDef> obstacles,
                 const ArenaDef& arena);
  ~BareBox2dScene();
  BareBox2dScene(BareBox2dScene&&) noexcept;
  BareBox2dScene& operator=(BareBox2dScene&&) noexcept;
  BareBox2dScene(const BareBox2dScene&) = delete;
  BareBox2dScene& operator=(const BareBox2dScene&) = delete;

  void step(double dt);  ///< dt > 0 finite
  int agent_count() const;
  Vec2 agent_position(int i) const;  ///< m, for tests
  double agent_theta(int i) const;   ///< rad, unwrapped Box2D angle

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockbox
