#pragma once
// A fake line-of-sight sensor for the nominal behaviours' tests: walls as segments; a way is clear unless it
// crosses one of them.
#include <vector>

#include "control/liveness_nominal.hpp"

namespace flockbox {

class WallSight final : public LineOfSight {
 public:
  WallSight(Vec2 a, Vec2 b) : walls_{{a, b}} {}
  explicit WallSight(std::vector<std::pair<Vec2, Vec2>> walls) : walls_(std::move(walls)) {}
  bool clear(const Vec2& p, const Vec2& q) const override {
    auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
    for (const auto& [a, b] : walls_) {
      const double d1 = cross(b - a, p - a), d2 = cross(b - a, q - a);
      const double d3 = cross(q - p, a - p), d4 = cross(q - p, b - p);
      if (d1 * d2 < 0.0 && d3 * d4 < 0.0) return false;
    }
    return true;
  }

 private:
  std::vector<std::pair<Vec2, Vec2>> walls_;
};

}  // namespace flockbox
