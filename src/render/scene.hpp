#pragma once
// Abstract scene (mjvScene style): plain data, no GL. Layers are drawn in order, items in order.
// Pixel space: origin top-left, x right, y down, pixel (i, j) covers [i, i+1] x [j, j+1].
// World space: metres, y up, mapped to pixels by a View.
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/math_types.hpp"
#include "render/colormap.hpp"
#include "render/image.hpp"

namespace flockbox::render {

/// Axis-aligned rectangle [min, max] (world units or pixels, by context).
struct Rect {
  Vec2 min{0.0, 0.0};
  Vec2 max{1.0, 1.0};
  double width() const { return max.x() - min.x(); }
  double height() const { return max.y() - min.y(); }
};

/// Maps world rect → pixel viewport (y up in world, y down in pixels). Scales may differ per axis.
struct View {
  Rect world{{0.0, 0.0}, {1.0, 1.0}};
  Rect pixels{{0.0, 0.0}, {1.0, 1.0}};  ///< viewport in pixel coordinates
  Vec2 to_pixels(const Vec2& w) const;
  Vec2 to_world(const Vec2& p) const;
  double scale_x() const { return pixels.width() / world.width(); }  ///< px per world unit
  double scale_y() const { return pixels.height() / world.height(); }
};

/// Uniform-scale view showing `world` centred in a (width x height) image with `margin_px` on each side.
View fit_view(const Rect& world, int width, int height, double margin_px = 20.0);
/// Same, inside the pixel rect `area` (e.g. leaving room for a legend column).
View fit_view(const Rect& world, const Rect& area, double margin_px = 20.0);
/// Bounding box of points (empty → unit rect), grown by `pad` world units on each side.
Rect bounding_rect(const std::vector<Vec2>& points, double pad = 0.0);

struct LineStyle {
  Color color{0, 0, 0, 255};
  float width_px = 1.0f;
  bool dashed = false;
  float dash_px = 6.0f;
  float gap_px = 4.0f;
};

/// Filled disc; radius in layer units (world units in world layers, px in screen layers).
struct Disc { Vec2 center; double radius = 1.0; Color color; };
/// Hollow circle; outline width in px; line.dashed dashes it along the arc.
struct Circle { Vec2 center; double radius = 1.0; LineStyle line; };
/// Open polyline (closed = true joins last to first). Round joins, butt ends.
struct Polyline { std::vector<Vec2> points; LineStyle line; bool closed = false; };
struct Segment { Vec2 a, b; LineStyle line; };
/// Arrow from → to with a filled triangular head of length head_px (px).
struct Arrow { Vec2 from, to; LineStyle line; float head_px = 8.0f; };
/// Filled simple polygon (convex or not, either orientation; ear-clipped), antialiased at its
/// boundary; outline.width_px > 0 adds a stroked edge.
struct Polygon { std::vector<Vec2> points; Color fill; LineStyle outline{{0, 0, 0, 0}, 0.0f}; };

/// Grid of scalar values over a world rect, colour-mapped; values (ny x nx), row 0 at rect.min.y,
/// sample (i, j) at the centre of cell (i, j). NaN → transparent.
struct ScalarImage {
  Rect rect;
  int nx = 0, ny = 0;
  std::vector<float> values;
  ColormapKind colormap = ColormapKind::Viridis;
  double vmin = 0.0, vmax = 0.0;  ///< vmin >= vmax → auto from data
  std::uint8_t alpha = 255;
  bool smooth = true;                 ///< bilinear between samples
  std::vector<double> contour_levels;  ///< drawn as lines (marching squares)
  LineStyle contour_line{{255, 255, 255, 160}, 1.0f};
};

enum class HAlign { Left, Center, Right };
enum class VAlign { Top, Middle, Baseline, Bottom };

/// Single-line UTF-8 text at a point (layer units); size in px; rotation in degrees CCW.
struct Text {
  Vec2 pos;
  std::string text;
  float size_px = 14.0f;
  Color color{0, 0, 0, 255};
  HAlign halign = HAlign::Left;
  VAlign valign = VAlign::Baseline;
  float rotation_deg = 0.0f;
};

using Item = std::variant<Disc, Circle, Polyline, Segment, Arrow, Polygon, ScalarImage, Text>;

enum class Space { World, Screen };

struct Layer {
  std::string name;
  Space space = Space::World;
  std::optional<View> view;  ///< world layers: overrides Scene::view
  std::optional<Rect> clip;  ///< scissor rect in pixels
  std::vector<Item> items;
};

struct Scene {
  int width = 0, height = 0;  ///< 0 → the renderer's size
  Color clear{255, 255, 255, 255};
  View view;
  std::vector<Layer> layers;
  Layer& add_layer(std::string name, Space space = Space::World);
};

/// Contour segments of a scalar image at `level`, in world coordinates (marching squares).
std::vector<std::pair<Vec2, Vec2>> contour_segments(const ScalarImage& img, double level);
/// Triangulates a simple polygon by ear clipping: index triples into `points`. Degenerate → empty.
std::vector<int> triangulate(const std::vector<Vec2>& points);

}  // namespace flockbox::render
