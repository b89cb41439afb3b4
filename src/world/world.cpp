#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "world/detail/box2d_scene.hpp"

namespace flockbox {

using detail::FixtureKind;
using detail::from_b2;
using detail::tag_index;
using detail::tag_kind;
using detail::tag_of;
using detail::to_b2;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class Listener final : public b2ContactListener {
 public:
  ContactStats stats;
  double time = 0.0;

  void BeginContact(b2Contact* c) override {
    const std::uintptr_t ta = tag_of(c->GetFixtureA());
    const std::uintptr_t tb = tag_of(c->GetFixtureB());
    const bool a_agent = tag_kind(ta) == FixtureKind::kAgent, b_agent = tag_kind(tb) == FixtureKind::kAgent;
    if (a_agent && b_agent) {
      if (stats.agent_agent_begins++ == 0) {
        stats.first_agent_agent_time = time;
        stats.first_pair_a = std::min(tag_index(ta), tag_index(tb));
        stats.first_pair_b = std::max(tag_index(ta), tag_index(tb));
      }
    } else if (a_agent || b_agent) {
      if (stats.agent_obstacle_begins++ == 0) {
        stats.first_agent_obstacle_time = time;
        stats.first_obstacle_agent = tag_index(a_agent ? ta : tb);
        stats.first_obstacle = tag_index(a_agent ? tb : ta);
      }
    }
  }
};

class StaticQuery final : public b2QueryCallback {
 public:
  std::vector<b2Fixture*> found;
  bool ReportFixture(b2Fixture* f) override {
    if (f->GetBody()->GetType() == b2_staticBody) found.push_back(f);
    return true;
  }
};

class StaticRay final : public b2RayCastCallback {
 public:
  bool blocked = false;
  float ReportFixture(b2Fixture* f, const b2Vec2&, const b2Vec2&, float) override {
    if (f->GetBody()->GetType() != b2_staticBody) return -1.0f;  // ignore agents, keep going
    blocked = true;
    return 0.0f;  // any static hit settles it
  }
};

std::string mode_name(ActuationMode m) { return m == ActuationMode::kVelocity ? "kVelocity" : "kForce"; }

}  // namespace

struct World::Impl {
  WorldDef def;
  detail::Box2dScene scene;
  Listener listener;
  std::vector<double> pending_accel;  // m/s², force-mode a commanded for the next step (speed-cap check)
  // Velocity mode: the unicycle's (v, ω), kept exact. Reading v back from the body would give the
  // chord speed along the new heading, v·sin(ωdt)/(ωdt), and shrink v every step of a turn.
  std::vector<double> speed, turn_rate;  // m/s, rad/s
  double time = 0.0;
  StepCapStats cap;

  // Counts agent i's command for this step as held at Box2D's cap (it asked for move m, turn r).
  void held(int i, double move, double turn) {
    if (cap.held_commands++ == 0) {
      cap.first_time = time;
      cap.first_agent = i;
      cap.first_move = move;
      cap.first_turn = turn;
    }
  }

  b2Body* body(int i) const {
    if (i < 0 || i >= static_cast<int>(scene.agents.size()))
      throw std::out_of_range("agent index " + std::to_string(i) + " not in [0, " +
                              std::to_string(scene.agents.size()) + ")");
    return scene.agents[static_cast<std::size_t>(i)];
  }

  void require_mode(ActuationMode m, const char* fn) const {
    if (def.mode != m)
      throw std::logic_error(std::string("World::") + fn + " needs ActuationMode::" + mode_name(m) +
                             ", world was built with " + mode_name(def.mode));
  }

  ObstacleProximity proximity(const b2Fixture* f, const Vec2& c, double r) const {
    const b2Shape* shape = f->GetShape();
    const b2Vec2 pt = to_b2(c);
    b2DistanceInput in;
    in.proxyA.Set(&pt, 1, 0.0f);
    in.proxyB.Set(shape, 0);
    in.transformA.SetIdentity();
    in.transformB = f->GetBody()->GetTransform();
    in.useRadii = false;  // circle obstacles come back as their centre; radii applied below in double
    b2SimplexCache cache;
    cache.count = 0;
    b2DistanceOutput out;
    b2Distance(&out, &cache, &in);

    ObstacleProximity p;
    p.obstacle = tag_index(tag_of(f));
    const Vec2 pb = from_b2(out.pointB);
    const Vec2 d = c - pb;
    const double dn = d.norm();
    if (shape->GetType() == b2Shape::e_circle) {
      const double ro = shape->m_radius;
      const Vec2 dir = dn > 0.0 ? Vec2(d / dn) : Vec2(1.0, 0.0);
      p.closest_point = pb + ro * dir;
      p.distance = dn - ro - r;
      return p;
    }
    // Polygon: GJK gives 0 when the centre is inside; then use the least-deep edge (signed distance).
    if (out.distance > 0.0f) {
      p.closest_point = pb;
      p.distance = dn - r;
      return p;
    }
    const auto* poly = static_cast<const b2PolygonShape*>(shape);
    const b2Transform& xf = f->GetBody()->GetTransform();
    double best = -kInf;
    Vec2 best_n(1.0, 0.0);
    for (int k = 0; k < poly->m_count; ++k) {
      const Vec2 n = from_b2(b2Mul(xf.q, poly->m_normals[k]));
      const Vec2 v = from_b2(b2Mul(xf, poly->m_vertices[k]));
      const double s = n.dot(c - v);
      if (s > best) {
        best = s;
        best_n = n;
      }
    }
    best = std::min(best, 0.0);
    p.closest_point = c - best * best_n;
    p.distance = best - r;
    return p;
  }
};

World::World(const WorldDef& def, std::span<const AgentBodyDef> agents, std::span<const ObstacleDef> obstacles,
             const ArenaDef& arena)
    : impl_(std::make_unique<Impl>()) {
  impl_->def = def;
  impl_->scene = detail::build_box2d_scene(def, agents, obstacles, arena);
  impl_->scene.world->SetContactListener(&impl_->listener);  // Impl is heap-allocated: stable across moves
  impl_->pending_accel.assign(agents.size(), 0.0);
  for (const AgentBodyDef& a : agents) impl_->speed.push_back(a.v0);
  impl_->turn_rate.assign(agents.size(), 0.0);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::command_velocity(int i, double v, double omega, double dt) {
  impl_->require_mode(ActuationMode::kVelocity, "command_velocity");
  b2Body* b = impl_->body(i);
  if (!std::isfinite(v) || !std::isfinite(omega) || !std::isfinite(dt) || dt < 0.0) {
    std::ostringstream m;
    m << "command_velocity(agent " << i << "): need finite v, omega and dt >= 0, got v=" << v << " omega=" << omega
      << " dt=" << dt;
    throw std::invalid_argument(m.str());
  }
  const double theta = b->GetAngle();
  if (dt > 0.0 && (std::abs(v) * dt > b2_maxTranslation || std::abs(omega) * dt > b2_maxRotation)) {
    impl_->held(i, std::abs(v) * dt, std::abs(omega) * dt);
    const double vmax = kStepCapFraction * b2_maxTranslation / dt, wmax = kStepCapFraction * b2_maxRotation / dt;
    v = std::clamp(v, -vmax, vmax);
    omega = std::clamp(omega, -wmax, wmax);
  }
  if (dt > 0.0) {
    const double h = 0.5 * omega * dt;
    const double sinc = std::abs(h) < 1e-8 ? 1.0 - h * h / 6.0 : std::sin(h) / h;
    b->SetLinearVelocity(detail::heading_velocity(theta + h, v * sinc));
  } else {
    b->SetLinearVelocity(detail::heading_velocity(theta, v));
  }
  b->SetAngularVelocity(static_cast<float>(omega));
  impl_->speed[static_cast<std::size_t>(i)] = v;
  impl_->turn_rate[static_cast<std::size_t>(i)] = omega;
}

void World::command_force(int i, double a, double omega_target, double dt) {
  impl_->require_mode(ActuationMode::kForce, "command_force");
  b2Body* b = impl_->body(i);
  if (!std::isfinite(a) || !std::isfinite(omega_target) || !std::isfinite(dt) || !(dt > 0.0)) {
    std::ostringstream m;
    m << "command_force(agent " << i << "): need finite a, omega_target and dt > 0, got a=" << a
      << " omega_target=" << omega_target << " dt=" << dt;
    throw std::invalid_argument(m.str());
  }
  const WorldDef& d = impl_->def;
  const double theta = b->GetAngle();
  const double m = b->GetMass(), inertia = b->GetInertia();
  const Vec2 perp = heading_perp_cw(theta);
  const double lateral = from_b2(b->GetLinearVelocity()).dot(perp);
  b->ApplyLinearImpulseToCenter(to_b2(-m * lateral * perp), true);

  const double acc = std::clamp(a, -d.max_force_accel, d.max_force_accel);
  const double vmax = kStepCapFraction * b2_maxTranslation / dt, wmax = kStepCapFraction * b2_maxRotation / dt;
  const double w0 = b->GetAngularVelocity();
  const double alpha = std::clamp((omega_target - w0) / dt * std::min(1.0, d.torque_gain * dt),
                                  -d.max_angular_accel, d.max_angular_accel);
  const double w1 = d.exact_turn_rate ? omega_target : w0 + alpha * dt;
  const Vec2 vel = from_b2(b->GetLinearVelocity());
  const double move = (vel.norm() + std::abs(acc) * dt) * dt;  // the bound step() checks
  if (move > b2_maxTranslation || std::abs(w0) * dt > b2_maxRotation || std::abs(w1) * dt > b2_maxRotation) {
    // Held: the velocities the force and torque would give after this step, within the caps, set directly.
    impl_->held(i, move, std::max(std::abs(w0), std::abs(w1)) * dt);
    const Vec2 v1 = vel + acc * dt * heading(theta);
    const double s = v1.norm() > vmax ? vmax / v1.norm() : 1.0;
    b->SetLinearVelocity(to_b2(s * v1));
    b->SetAngularVelocity(static_cast<float>(std::clamp(w1, -wmax, wmax)));
    impl_->pending_accel[static_cast<std::size_t>(i)] = 0.0;
    return;
  }
  b->ApplyForceToCenter(to_b2(m * acc * heading(theta)), true);
  impl_->pending_accel[static_cast<std::size_t>(i)] = acc;

  if (d.exact_turn_rate) {
    // An ideal rate loop: the heading after the step is exactly θ + ω dt, as the flockbox filter's
    // step model assumes (a torque lag would turn the body along a different arc than certified).
    b->SetAngularVelocity(static_cast<float>(omega_target));
    return;
  }
  b->ApplyTorque(static_cast<float>(inertia * alpha), true);
}

void World::step(double dt) {
  if (!std::isfinite(dt) || !(dt > 0.0))
    throw std::invalid_argument("World::step: dt must be finite and > 0, got " + std::to_string(dt));
  Impl& im = *impl_;
  for (std::size_t i = 0; i < im.scene.agents.size(); ++i) {
    const b2Body* b = im.scene.agents[i];
    const double speed = from_b2(b->GetLinearVelocity()).norm() + std::abs(im.pending_accel[i]) * dt;
    const double w = std::abs(static_cast<double>(b->GetAngularVelocity()));
    if (speed * dt > b2_maxTranslation || w * dt > b2_maxRotation) {
      std::ostringstream m;
      m << "World::step: agent " << i << " would move " << speed * dt << " m and turn " << w * dt
        << " rad in dt=" << dt << " s; Box2D caps a step at " << b2_maxTranslation << " m and " << b2_maxRotation
        << " rad (b2_maxTranslation, b2_maxRotation)";
      throw std::invalid_argument(m.str());
    }
  }
  im.listener.time = im.time;
  im.scene.world->Step(static_cast<float>(dt), im.def.velocity_iterations, im.def.position_iterations);
  detail::rewrap_angles(im.scene.agents);
  std::fill(im.pending_accel.begin(), im.pending_accel.end(), 0.0);
  im.time += dt;
}

AgentKinematics World::agent(int i) const {
  const b2Body* b = impl_->body(i);
  AgentKinematics k;
  k.position = from_b2(b->GetPosition());
  const double theta = b->GetAngle();
  k.theta = wrap_angle(theta);
  k.velocity = from_b2(b->GetLinearVelocity());
  k.body_v = k.velocity.dot(heading(theta));
  k.lateral_speed = k.velocity.dot(heading_perp_cw(theta));
  if (impl_->def.mode == ActuationMode::kVelocity) {
    k.v = impl_->speed[static_cast<std::size_t>(i)];
    k.omega = impl_->turn_rate[static_cast<std::size_t>(i)];
  } else {
    k.v = k.body_v;
    k.omega = b->GetAngularVelocity();
  }
  return k;
}

int World::agent_count() const { return static_cast<int>(impl_->scene.agents.size()); }
double World::agent_radius(int i) const {
  impl_->body(i);
  return impl_->scene.agent_radius[static_cast<std::size_t>(i)];
}
int World::obstacle_count() const { return impl_->scene.obstacle_count; }
int World::wall_count() const { return impl_->scene.wall_count; }
double World::time() const { return impl_->time; }
const WorldDef& World::def() const { return impl_->def; }
ContactStats World::contacts() const { return impl_->listener.stats; }
StepCapStats World::step_cap() const { return impl_->cap; }

int World::touching_agent_pairs() const {
  int n = 0;
  for (const b2Contact* c = impl_->scene.world->GetContactList(); c; c = c->GetNext())
    if (c->IsTouching() && tag_kind(tag_of(c->GetFixtureA())) == FixtureKind::kAgent &&
        tag_kind(tag_of(c->GetFixtureB())) == FixtureKind::kAgent)
      ++n;
  return n;
}

int World::touching_obstacle_pairs() const {
  int n = 0;
  for (const b2Contact* c = impl_->scene.world->GetContactList(); c; c = c->GetNext())
    if (c->IsTouching() && (tag_kind(tag_of(c->GetFixtureA())) == FixtureKind::kObstacle) !=
                               (tag_kind(tag_of(c->GetFixtureB())) == FixtureKind::kObstacle))
      ++n;
  return n;
}

double World::min_agent_surface_gap() const {
  const auto& agents = impl_->scene.agents;
  const auto& radius = impl_->scene.agent_radius;
  const std::size_t n = agents.size();
  if (n < 2) return kInf;
  std::vector<Vec2> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = from_b2(agents[i]->GetPosition());
  const double r_max = *std::max_element(radius.begin(), radius.end());
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a].x() < p[b].x(); });
  // Sweep along x: once the x gap alone exceeds the best surface gap, later agents cannot beat it.
  double best = kInf;
  for (std::size_t ia = 0; ia < n; ++ia) {
    const std::size_t a = order[ia];
    for (std::size_t ib = ia + 1; ib < n; ++ib) {
      const std::size_t b = order[ib];
      if (p[b].x() - p[a].x() - radius[a] - r_max >= best) break;
      best = std::min(best, (p[a] - p[b]).norm() - radius[a] - radius[b]);
    }
  }
  return best;
}

void World::sense_obstacles(int agent, double range, std::vector<ObstacleProximity>& out) const {
  const b2Body* b = impl_->body(agent);
  if (!std::isfinite(range) || range < 0.0)
    throw std::invalid_argument("sense_obstacles(agent " + std::to_string(agent) +
                                "): range must be finite and >= 0, got " + std::to_string(range));
  out.clear();
  const double r = impl_->scene.agent_radius[static_cast<std::size_t>(agent)];
  const Vec2 c = from_b2(b->GetPosition());
  const double ext = r + range;
  b2AABB box;
  box.lowerBound = to_b2(c - Vec2(ext, ext));
  box.upperBound = to_b2(c + Vec2(ext, ext));
  StaticQuery q;
  impl_->scene.world->QueryAABB(&q, box);
  for (const b2Fixture* f : q.found) {
    ObstacleProximity p = impl_->proximity(f, c, r);
    if (p.distance <= range) out.push_back(p);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.obstacle < y.obstacle; });
}

double World::min_obstacle_clearance(int agent) const {
  const b2Body* b = impl_->body(agent);
  const auto& sc = impl_->scene;
  if (sc.statics.empty()) return kInf;
  const Vec2 c = from_b2(b->GetPosition());
  const Vec2 lo = from_b2(sc.static_bounds.lowerBound), hi = from_b2(sc.static_bounds.upperBound);
  // Farthest corner of the static bounds: every obstacle lies within this range.
  const double far = std::hypot(std::max(std::abs(c.x() - lo.x()), std::abs(c.x() - hi.x())),
                                std::max(std::abs(c.y() - lo.y()), std::abs(c.y() - hi.y()))) + 1.0;
  std::vector<ObstacleProximity> found;
  for (double range = 1.0;; range *= 4.0) {
    sense_obstacles(agent, std::min(range, far), found);
    if (!found.empty() || range >= far) break;
  }
  double best = kInf;
  for (const auto& p : found) best = std::min(best, p.distance);
  return best;
}

bool World::line_of_sight(const Vec2& a, const Vec2& b) const {
  if (!std::isfinite(a.x()) || !std::isfinite(a.y()) || !std::isfinite(b.x()) || !std::isfinite(b.y()))
    throw std::invalid_argument("line_of_sight: endpoints must be finite");
  const b2Vec2 pa = to_b2(a), pb = to_b2(b);
  if (b2DistanceSquared(pa, pb) < 1e-12f) {  // Box2D rejects zero-length rays: test the point instead
    b2AABB box;
    box.lowerBound = pa;
    box.upperBound = pa;
    StaticQuery q;
    impl_->scene.world->QueryAABB(&q, box);
    for (const b2Fixture* f : q.found)
      if (f->TestPoint(pa)) return false;
    return true;
  }
  StaticRay ray;
  impl_->scene.world->RayCast(&ray, pa, pb);
  return !ray.blocked;
}

void World::set_agent_state(int i, const Vec2& p, double theta, double v, double omega, double lateral) {
  b2Body* b = impl_->body(i);
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(theta) || !std::isfinite(v) ||
      !std::isfinite(omega) || !std::isfinite(lateral)) {
    std::ostringstream m;
    m << "set_agent_state(agent " << i << "): need finite values, got p=(" << p.x() << ", " << p.y()
      << ") theta=" << theta << " v=" << v << " omega=" << omega << " lateral=" << lateral;
    throw std::invalid_argument(m.str());
  }
  b->SetTransform(to_b2(p), static_cast<float>(theta));
  b->SetLinearVelocity(to_b2(v * heading(theta) + lateral * heading_perp_cw(theta)));
  b->SetAngularVelocity(static_cast<float>(omega));
  impl_->speed[static_cast<std::size_t>(i)] = v;
  impl_->turn_rate[static_cast<std::size_t>(i)] = omega;
}

}  // namespace flockbox
