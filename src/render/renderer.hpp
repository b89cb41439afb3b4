#pragma once
// Renders a Scene off-screen (OSMesa, GL 3.3 core shaders) into an RGBA8 image.
// Antialiasing is analytic in the shaders (signed distance of discs, rings and lines, 1 px ramp),
// so results are deterministic; polygon fills use the pixel-centre rule plus an outside half-pixel fringe.
#include <cstddef>
#include <memory>
#include <string>

#include "render/image.hpp"
#include "render/scene.hpp"
#include "render/text.hpp"

namespace flockbox::render {

struct RendererDef {
  int width = 800;   ///< px, 1..8192; used when Scene::width/height are 0
  int height = 600;  ///< px, 1..8192
  std::string font_path = kDefaultFontPath;
  /// Polylines are simplified so no dropped point is farther than this (px) from the drawn line; 0 = exact.
  double polyline_tolerance_px = 0.25;
};
RendererDef DefaultRendererDef();

/// Counters of the last render() call.
struct RenderStats {
  std::size_t shapes = 0;      ///< SDF quads (discs, rings, line segments, arrow heads)
  std::size_t triangles = 0;   ///< fills, heat maps, glyphs
  std::size_t draw_calls = 0;
  double build_ms = 0.0;       ///< CPU geometry
  double gl_ms = 0.0;          ///< upload + draw + read-back
};

class Renderer {
 public:
  /// Throws std::invalid_argument for bad sizes, std::runtime_error for a missing font or GL failure.
  explicit Renderer(RendererDef def = DefaultRendererDef());
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Image render(const Scene& scene);
  const RendererDef& def() const { return def_; }
  /// GL_VERSION string and profile, for logs.
  std::string gl_info() const;
  /// Text metrics with the renderer's font (for layout by callers).
  TextMetrics measure_text(const std::string& text, float size_px);
  const RenderStats& last_stats() const;

 private:
  struct Impl;
  RendererDef def_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockbox::render
