#include "control/leader_navigation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flockbox {

NavigationOptions DefaultNavigationOptionsDef() { return NavigationOptions{}; }

void validate(const NavigationOptions& o) {
  std::ostringstream os;
  auto need = [&](bool ok, const char* name, double value, const char* rule) {
    if (!ok) os << name << "=" << value << " " << rule << "; ";
  };
  need(o.stall_time > 0.0 && std::isfinite(o.stall_time), "stall_time", o.stall_time, "must be > 0");
  need(o.progress_distance > 0.0 && std::isfinite(o.progress_distance), "progress_distance", o.progress_distance,
       "must be > 0");
  need(o.hit_range > 0.0 && std::isfinite(o.hit_range), "hit_range", o.hit_range, "must be > 0");
  need(o.follow_distance > 0.0 && o.follow_distance < o.hit_range, "follow_distance", o.follow_distance,
       "must be in (0, hit_range)");
  need(o.follow_gain > 0.0 && std::isfinite(o.follow_gain), "follow_gain", o.follow_gain, "must be > 0");
  need(o.follow_speed > 0.0 && std::isfinite(o.follow_speed), "follow_speed", o.follow_speed, "must be > 0");
  need(o.follow_timeout > 0.0 && std::isfinite(o.follow_timeout), "follow_timeout", o.follow_timeout, "must be > 0");
  if (!os.str().empty()) throw std::invalid_argument("navigation: " + os.str());
}

namespace {

// Outward unit normal of a sensed obstacle at the agent (false when the agent sits on its outline).
bool normal_of(const SensedObstacle& ob, const Vec2& p, Vec2& n) {
  const Vec2 away = p - ob.closest_point;
  const double d = away.norm();
  if (!(d > 0.0)) return false;
  n = away / d;
  return true;
}

Vec2 clockwise(const Vec2& n) { return Vec2(n.y(), -n.x()); }

// The nearest obstacle within hit_range that the goal direction points into, or null.
const SensedObstacle* blocking(const Vec2& d, const Vec2& p, std::span<const SensedObstacle> obstacles, double range,
                               Vec2& n_out) {
  const SensedObstacle* best = nullptr;
  for (const SensedObstacle& ob : obstacles) {
    Vec2 n;
    if (!(ob.distance < range) || !normal_of(ob, p, n) || !(d.dot(n) < 0.0)) continue;
    if (!best || ob.distance < best->distance) {
      best = &ob;
      n_out = n;
    }
  }
  return best;
}

}  // namespace

bool navigate(const Vec2& goal_dir, const Vec2& grad, const Vec2& position, std::span<const SensedObstacle> obstacles,
              double speed, double dt, const NavigationOptions& opt, NavigationState& st, Vec2& U) {
  if (st.has_prev) st.j_est += 0.5 * (grad + st.g_prev).dot(position - st.p_prev);
  st.has_prev = true;
  st.p_prev = position;
  st.g_prev = grad;
  const double step = opt.progress_distance * grad.norm();
  if (st.j_est > st.j_ref + step) {
    st.j_ref = st.j_est;
    st.stalled = 0.0;
  } else {
    st.stalled += dt;
  }
  Vec2 n;
  if (!st.following) {
    const SensedObstacle* ob = st.stalled >= opt.stall_time ? blocking(goal_dir, position, obstacles, opt.hit_range, n) : nullptr;
    if (!ob) return false;
    st.following = true;
    st.j_hit = st.j_est;
    st.side = goal_dir.dot(clockwise(n)) >= 0.0 ? 1.0 : -1.0;
    st.follow_time = 0.0;
    st.budget = opt.follow_timeout;
    ++st.hits;
  } else if (st.j_est > st.j_hit + step && !blocking(goal_dir, position, obstacles, opt.hit_range, n)) {
    st.following = false;
    st.j_ref = st.j_est;
    st.stalled = 0.0;
    return false;
  }
  // Follow the nearest obstacle (the list is nearest first); nothing sensed: the boundary is lost.
  const SensedObstacle* near = nullptr;
  for (const SensedObstacle& ob : obstacles)
    if (normal_of(ob, position, n)) {
      near = &ob;
      break;
    }
  if (!near) {
    st.following = false;
    return false;
  }
  st.follow_time += dt;
  if (st.follow_time > st.budget) {
    st.side = -st.side;
    st.budget *= 2.0;
    st.follow_time = 0.0;
  }
  const double w = std::clamp(opt.follow_gain * (near->distance - opt.follow_distance), -1.0, 1.0);
  U = speed * (std::sqrt(1.0 - w * w) * st.side * clockwise(n) - w * n);
  return true;
}

}  // namespace flockbox
