#pragma once
// Simulation-free snapshot of a flock (filled by the viz layer) and its paper-styled Scene.
#include <optional>
#include <string>
#include <vector>

#include "render/scene.hpp"

namespace flockbox::render {

enum class AgentRole { Follower, Leader };

struct FrameEdge {
  int i = 0, j = 0;     ///< agent indices
  bool active = false;  ///< CBF constraint active → highlighted
};

struct CircleObstacle {
  Vec2 center{0.0, 0.0};
  double radius = 1.0;  ///< m
};

/// Sampled scalar field: values (ny x nx), row 0 at rect.min.y, samples at cell centres.
struct FieldGrid {
  Rect rect;
  int nx = 0, ny = 0;
  std::vector<float> values;
};

enum class LegendSymbol { Disc, Ring, Line, Arrow };
struct LegendEntry {
  std::string label;
  Color color;
  LegendSymbol symbol = LegendSymbol::Line;
  bool dashed = false;
};

struct FrameData {
  std::vector<Vec2> positions;              ///< (n) m
  std::vector<double> radii;                ///< (n), (1) or empty → FrameStyle::default_radius; m
  std::vector<double> headings;             ///< (n) rad, or empty (no heading arrows)
  std::vector<AgentRole> roles;             ///< (n) or empty (all followers)
  std::vector<Vec2> initial_positions;      ///< (n) or empty
  std::vector<std::vector<Vec2>> trails;    ///< (n x k) past positions, oldest first, or empty
  std::vector<FrameEdge> edges;
  std::vector<Vec2> gradient_arrows;        ///< (n) gradient-difference vectors (drawn × gradient_scale), or empty
  std::vector<std::vector<Vec2>> obstacle_polygons;
  std::vector<CircleObstacle> obstacle_circles;
  std::optional<Vec2> source;               ///< field source / optimum
  std::optional<FieldGrid> field;           ///< heat map + contours
  std::optional<double> time;               ///< s, printed as "t = 12.50 s"
  std::string title;
  std::string panel;                        ///< panel tag drawn top left, e.g. "(a)"; empty → none
  std::vector<LegendEntry> legend;          ///< empty → automatic entries for what is drawn
  std::optional<Rect> camera;               ///< world rect to fit; unset → frame_extent (all data, not the field)
  /// Preferred top-left corners (px) of the legend and the scale bar, tried first (e.g. the previous
  /// frame's, so the overlays of a video stand still until data move under them).
  std::optional<Vec2> legend_hint, scale_bar_hint;
};

struct FrameStyle {
  Color background{255, 255, 255, 255};
  Color leader{220, 30, 30, 255};
  Color follower{0, 0, 0, 255};
  Color initial{120, 120, 120, 255};
  Color heading{0, 160, 0, 255};
  Color gradient{230, 0, 0, 255};
  Color edge{30, 80, 230, 200};
  Color active_edge{255, 140, 0, 255};
  Color trail{70, 70, 70, 110};
  Color leader_trail{220, 30, 30, 140};
  Color source{230, 0, 230, 255};  ///< hollow target ring drawn above the agents (never hides the leader)
  Color obstacle{150, 150, 150, 255};
  Color obstacle_edge{90, 90, 90, 255};
  Color text{0, 0, 0, 255};
  double default_radius = 0.2;  ///< m
  float heading_px = 16.0f;     ///< heading arrow length beyond the body, px
  double gradient_scale = 1.0;  ///< world m per unit of gradient difference
  float edge_px = 1.0f, active_edge_px = 2.5f, trail_px = 1.0f;
  bool show_heatmap = true;
  bool show_contours = true;
  int contour_count = 8;
  bool show_trails = true, show_edges = true, show_legend = true, show_scale_bar = true, show_time = true;
  double margin_px = 10.0;  ///< between the fitted world rect and the data area's border
  float font_px = 14.0f;
  /// From this many agents on, edges are drawn solid and thin and edges/trails fade as sqrt(crowd_n / n)
  /// (dashed per-edge lines swamp a crowded picture).
  int crowd_n = 50;
};
FrameStyle DefaultFrameStyle();

/// Where build_frame_scene puts things (pixels). The world is fitted into `data`, keeping its aspect
/// ratio; the legend and the scale bar sit inside `data` where the rasterised data (agents, trails,
/// edges, arrows, obstacles, source) leaves room, otherwise in a strip reserved beside (legend) or
/// below (scale bar) the data area.
struct FrameLayout {
  View view;                      ///< world → pixels
  Rect data;                      ///< pixel rect the world is fitted into
  Rect header;                    ///< title / time strip (height 0 without either)
  std::optional<Rect> legend;     ///< legend box
  std::optional<Rect> scale_bar;  ///< scale bar with its label
  bool legend_strip = false, scale_bar_strip = false;  ///< placed in a reserved strip
  double scale_bar_m = 0.0;       ///< length of the scale bar, m
};

/// The world rect auto-fit uses: agents, trails, initial positions, obstacles, source (+ radii, 2.5 % pad).
Rect frame_extent(const FrameData& frame, const FrameStyle& style = DefaultFrameStyle());
/// Throws std::invalid_argument when per-agent arrays do not match positions.size().
FrameLayout layout_frame(const FrameData& frame, int width, int height, const FrameStyle& style = DefaultFrameStyle());
/// Layers: "field", "obstacles", "trails", "edges", "agents" (world), then "header", "legend",
/// "scale_bar" (screen; the panel tag, time and title are in "header"). Throws like layout_frame.
Scene build_frame_scene(const FrameData& frame, int width, int height, const FrameStyle& style = DefaultFrameStyle());
/// Same with a layout computed before (layout_frame of the same frame, size and style).
Scene build_frame_scene(const FrameData& frame, const FrameLayout& layout, int width, int height,
                        const FrameStyle& style = DefaultFrameStyle());

}  // namespace flockbox::render
