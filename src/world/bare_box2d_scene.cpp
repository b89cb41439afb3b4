#include "world/bare_box2d_scene.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "world/detail/box2d_scene.hpp"

namespace flockbox {

struct BareBox2dScene::Impl {
  WorldDef def;
  detail::Box2dScene scene;
  std::vector<double> v0;  // m/s per agent
};

BareBox2dScene::BareBox2dScene(const WorldDef& def, std::span<const AgentBodyDef> agents,
                               std::span<const ObstacleDef> obstacles, const ArenaDef& arena)
    : impl_(std::make_unique<Impl>()) {
  impl_->def = def;
  impl_->scene = detail::build_box2d_scene(def, agents, obstacles, arena);
  for (const AgentBodyDef& a : agents) impl_->v0.push_back(a.v0);
}

BareBox2dScene::~BareBox2dScene() = default;
BareBox2dScene::BareBox2dScene(BareBox2dScene&&) noexcept = default;
BareBox2dScene& BareBox2dScene::operator=(BareBox2dScene&&) noexcept = default;

void BareBox2dScene::step(double dt) {
  if (!std::isfinite(dt) || !(dt > 0.0))
    throw std::invalid_argument("BareBox2dScene::step: dt must be finite and > 0, got " + std::to_string(dt));
  auto& agents = impl_->scene.agents;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    agents[i]->SetLinearVelocity(detail::heading_velocity(agents[i]->GetAngle(), impl_->v0[i]));
    agents[i]->SetAngularVelocity(0.0f);
  }
  impl_->scene.world->Step(static_cast<float>(dt), impl_->def.velocity_iterations, impl_->def.position_iterations);
  detail::rewrap_angles(agents);
}

int BareBox2dScene::agent_count() const { return static_cast<int>(impl_->scene.agents.size()); }

Vec2 BareBox2dScene::agent_position(int i) const {
  if (i < 0 || i >= agent_count())
    throw std::out_of_range("agent index " + std::to_string(i) + " not in [0, " + std::to_string(agent_count()) + ")");
  return detail::from_b2(impl_->scene.agents[static_cast<std::size_t>(i)]->GetPosition());
}

double BareBox2dScene::agent_theta(int i) const {
  if (i < 0 || i >= agent_count())
    throw std::out_of_range("agent index " + std::to_string(i) + " not in [0, " + std::to_string(agent_count()) + ")");
  return impl_->scene.agents[static_cast<std::size_t>(i)]->GetAngle();
}

}  // namespace flockbox
