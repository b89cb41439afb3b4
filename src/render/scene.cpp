#include "render/scene.hpp"

#include <algorithm>
#include <cmath>

namespace flockbox::render {

Vec2 View::to_pixels(const Vec2& w) const {
  return {pixels.min.x() + (w.x() - world.min.x()) * scale_x(),
          pixels.max.y() - (w.y() - world.min.y()) * scale_y()};
}

Vec2 View::to_world(const Vec2& p) const {
  return {world.min.x() + (p.x() - pixels.min.x()) / scale_x(),
          world.min.y() + (pixels.max.y() - p.y()) / scale_y()};
}

View fit_view(const Rect& world, const Rect& area, double margin_px) {
  const double aw = std::max(1.0, area.width() - 2.0 * margin_px), ah = std::max(1.0, area.height() - 2.0 * margin_px);
  const double ww = std::max(world.width(), 1e-9), wh = std::max(world.height(), 1e-9);
  const double s = std::min(aw / ww, ah / wh);
  const Vec2 c = 0.5 * (world.min + world.max);
  const Vec2 half(0.5 * area.width() / s, 0.5 * area.height() / s);
  View v;
  v.world = {c - half, c + half};
  v.pixels = area;
  return v;
}

View fit_view(const Rect& world, int width, int height, double margin_px) {
  return fit_view(world, Rect{{0.0, 0.0}, {static_cast<double>(width), static_cast<double>(height)}}, margin_px);
}

Rect bounding_rect(const std::vector<Vec2>& points, double pad) {
  if (points.empty()) return {{0.0, 0.0}, {1.0, 1.0}};
  Rect r{points[0], points[0]};
  for (const Vec2& p : points) {
    r.min = r.min.cwiseMin(p);
    r.max = r.max.cwiseMax(p);
  }
  r.min -= Vec2(pad, pad);
  r.max += Vec2(pad, pad);
  return r;
}

Layer& Scene::add_layer(std::string name, Space space) {
  layers.push_back(Layer{std::move(name), space, std::nullopt, std::nullopt, {}});
  return layers.back();
}

std::vector<std::pair<Vec2, Vec2>> contour_segments(const ScalarImage& img, double level) {
  std::vector<std::pair<Vec2, Vec2>> out;
  if (img.nx < 2 || img.ny < 2 || img.values.size() != static_cast<std::size_t>(img.nx) * img.ny) return out;
  const double dx = img.rect.width() / img.nx, dy = img.rect.height() / img.ny;
  auto val = [&](int i, int j) { return static_cast<double>(img.values[static_cast<std::size_t>(j) * img.nx + i]); };
  auto pos = [&](double i, double j) { return Vec2(img.rect.min.x() + (i + 0.5) * dx, img.rect.min.y() + (j + 0.5) * dy); };
  for (int j = 0; j + 1 < img.ny; ++j) {
    for (int i = 0; i + 1 < img.nx; ++i) {
      const double v00 = val(i, j), v10 = val(i + 1, j), v11 = val(i + 1, j + 1), v01 = val(i, j + 1);
      if (std::isnan(v00) || std::isnan(v10) || std::isnan(v11) || std::isnan(v01)) continue;
      const int c = (v00 >= level ? 1 : 0) | (v10 >= level ? 2 : 0) | (v11 >= level ? 4 : 0) | (v01 >= level ? 8 : 0);
      if (c == 0 || c == 15) continue;
      auto t = [&](double a, double b) { return (a == b) ? 0.5 : std::clamp((level - a) / (b - a), 0.0, 1.0); };
      // Edges: 0 bottom, 1 right, 2 top, 3 left.
      auto edge = [&](int e) {
        switch (e) {
          case 0: return pos(i + t(v00, v10), j);
          case 1: return pos(i + 1, j + t(v10, v11));
          case 2: return pos(i + t(v01, v11), j + 1);
          default: return pos(i, j + t(v00, v01));
        }
      };
      auto seg = [&](int a, int b) { out.emplace_back(edge(a), edge(b)); };
      const bool centre_high = 0.25 * (v00 + v10 + v11 + v01) >= level;
      switch (c) {
        case 1: case 14: seg(3, 0); break;
        case 2: case 13: seg(0, 1); break;
        case 3: case 12: seg(3, 1); break;
        case 4: case 11: seg(1, 2); break;
        case 6: case 9: seg(0, 2); break;
        case 7: case 8: seg(3, 2); break;
        case 5:
          if (centre_high) { seg(0, 1); seg(2, 3); } else { seg(3, 0); seg(1, 2); }
          break;
        case 10:
          if (centre_high) { seg(3, 0); seg(1, 2); } else { seg(0, 1); seg(2, 3); }
          break;
        default: break;
      }
    }
  }
  return out;
}

namespace {
double cross(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}
bool inside_tri(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}
}  // namespace

std::vector<int> triangulate(const std::vector<Vec2>& pts) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    if (!idx.empty() && (pts[static_cast<std::size_t>(idx.back())] - pts[static_cast<std::size_t>(i)]).norm() < 1e-12) continue;
    idx.push_back(i);
  }
  while (idx.size() > 1 && (pts[static_cast<std::size_t>(idx.front())] - pts[static_cast<std::size_t>(idx.back())]).norm() < 1e-12) idx.pop_back();
  std::vector<int> tris;
  if (idx.size() < 3) return tris;
  double area = 0.0;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const Vec2& a = pts[static_cast<std::size_t>(idx[i])];
    const Vec2& b = pts[static_cast<std::size_t>(idx[(i + 1) % idx.size()])];
    area += a.x() * b.y() - b.x() * a.y();
  }
  if (std::abs(area) < 1e-15) return tris;
  if (area < 0) std::reverse(idx.begin(), idx.end());  // make CCW
  auto P = [&](int k) -> const Vec2& { return pts[static_cast<std::size_t>(k)]; };
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * pts.size() * pts.size() + 16) {
    bool clipped = false;
    const std::size_t n = idx.size();
    for (std::size_t i = 0; i < n; ++i) {
      ++guard;
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      if (cross(P(a), P(b), P(c)) <= 1e-15) continue;  // reflex or collinear
      bool empty = true;
      for (const int k : idx) {
        if (k == a || k == b || k == c) continue;
        if (inside_tri(P(k), P(a), P(b), P(c))) { empty = false; break; }
      }
      if (!empty) continue;
      tris.insert(tris.end(), {a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) {
      // Not simple (or only collinear ears left): drop a collinear vertex if any, else fan the rest.
      bool dropped = false;
      for (std::size_t i = 0; i < n && !dropped; ++i) {
        if (std::abs(cross(P(idx[(i + n - 1) % n]), P(idx[i]), P(idx[(i + 1) % n]))) <= 1e-15) {
          idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
          dropped = true;
        }
      }
      if (!dropped) {
        for (std::size_t i = 1; i + 1 < idx.size(); ++i) tris.insert(tris.end(), {idx[0], idx[i], idx[i + 1]});
        return tris;
      }
    }
  }
  if (idx.size() == 3 && cross(P(idx[0]), P(idx[1]), P(idx[2])) > 0) tris.insert(tris.end(), {idx[0], idx[1], idx[2]});
  return tris;
}

}  // namespace flockbox::render
