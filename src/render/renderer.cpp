#include "render/renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

#include "render/gl_functions.hpp"
#include "render/osmesa_context.hpp"

namespace flockbox::render {

RendererDef DefaultRendererDef() { return RendererDef{}; }

namespace {

// SDF shapes: disc (0), ring (1), line segment (2), triangle (3), polygon edge fringe (4: the outer
// half pixel of a fill's edge, so fills are antialiased without seams between their triangles).
// Positions in px, y down.
constexpr const char* kShapeVs = R"(#version 330 core
layout(location = 0) in vec4 a_geom;   // disc/ring: cx, cy, r, -; line: x0, y0, x1, y1
layout(location = 1) in vec4 a_color;
layout(location = 2) in vec4 a_p;      // kind, half width, dash, gap
layout(location = 3) in vec2 a_q;      // dash offset, cap flags (1 round start, 2 round end)
layout(location = 4) in vec2 a_corner; // quad corner in {-1, 1}^2
uniform vec2 u_viewport;
out vec2 v_local;
out vec4 v_color;
flat out vec4 v_p;
flat out vec4 v_q;
void main() {
  vec2 corner = a_corner;
  int kind = int(a_p.x + 0.5);
  vec2 pos;
  float extra;
  if (kind == 2 || kind == 4) {
    vec2 p0 = a_geom.xy;
    vec2 d = a_geom.zw - p0;
    float len = length(d);
    vec2 t = len > 1e-6 ? d / len : vec2(1.0, 0.0);
    vec2 n = vec2(-t.y, t.x);
    int flags = int(a_q.y + 0.5);
    float ext = a_p.y + 1.0;
    float us = (flags & 1) != 0 ? ext : 1.0;
    float ue = (flags & 2) != 0 ? ext : 1.0;
    float u = corner.x < 0.0 ? -us : len + ue;
    float v = corner.y * ext;
    pos = p0 + t * u + n * v;
    v_local = vec2(u, v);
    extra = len;
  } else if (kind == 3) {  // triangle (a_geom.xy, a_geom.zw, a_p.yz): its box + 1 px
    vec2 lo = min(min(a_geom.xy, a_geom.zw), a_p.yz) - 1.0;
    vec2 hi = max(max(a_geom.xy, a_geom.zw), a_p.yz) + 1.0;
    pos = mix(lo, hi, corner * 0.5 + 0.5);
    v_local = pos;
    extra = 0.0;
  } else {
    float R = a_geom.z + (kind == 1 ? a_p.y : 0.0) + 1.0;
    v_local = corner * R;
    pos = a_geom.xy + v_local;
    extra = a_geom.z;
  }
  v_color = a_color;
  v_p = a_p;
  v_q = kind == 3 ? a_geom : vec4(a_q, extra, 0.0);
  gl_Position = vec4(pos.x / u_viewport.x * 2.0 - 1.0, 1.0 - pos.y / u_viewport.y * 2.0, 0.0, 1.0);
}
)";

constexpr const char* kShapeFs = R"(#version 330 core
in vec2 v_local;
in vec4 v_color;
flat in vec4 v_p;
flat in vec4 v_q;
out vec4 o_color;
float dash_cov(float s, float dash, float gap) {
  if (dash <= 0.0) return 1.0;
  float period = dash + gap;
  float q = mod(s, period);
  float d = q <= dash ? min(q, dash - q) : -min(q - dash, period - q);
  return clamp(d + 0.5, 0.0, 1.0);
}
void main() {
  int kind = int(v_p.x + 0.5);
  float cov;
  if (kind == 0) {
    cov = clamp(v_q.z - length(v_local) + 0.5, 0.0, 1.0);
  } else if (kind == 1) {
    float r = length(v_local);
    cov = clamp(v_p.y - abs(r - v_q.z) + 0.5, 0.0, 1.0);
    // Dashes along the arc (atan only for dashed rings); the CPU makes the period divide the circumference.
    if (v_p.z > 0.0) cov *= dash_cov((atan(v_local.y, v_local.x) + 3.14159265) * v_q.z, v_p.z, v_p.w);
  } else if (kind == 4) {
    float u = v_local.x, v = v_local.y, len = v_q.z;
    if (v <= 0.0 || u < 0.0 || u > len) discard;  // outside only: the fill covers the pixel centres inside
    cov = clamp(0.5 - v, 0.0, 1.0);
  } else if (kind == 3) {
    vec2 a = v_q.xy, b = v_q.zw, c = v_p.yz;
    float o = sign((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    vec2 e0 = b - a, e1 = c - b, e2 = a - c;
    vec2 pa = v_local - a, pb = v_local - b, pc = v_local - c;
    float d0 = o * (e0.x * pa.y - e0.y * pa.x) / max(length(e0), 1e-6);
    float d1 = o * (e1.x * pb.y - e1.y * pb.x) / max(length(e1), 1e-6);
    float d2 = o * (e2.x * pc.y - e2.y * pc.x) / max(length(e2), 1e-6);
    cov = clamp(min(d0, min(d1, d2)) + 0.5, 0.0, 1.0);
  } else {
    float u = v_local.x, v = v_local.y, len = v_q.z;
    int flags = int(v_q.y + 0.5);
    bool rs = (flags & 1) != 0, re = (flags & 2) != 0;
    float dist = abs(v);
    if (u < 0.0 && rs) dist = length(vec2(u, v));
    else if (u > len && re) dist = length(vec2(u - len, v));
    cov = clamp(v_p.y - dist + 0.5, 0.0, 1.0);
    if (!rs) cov *= clamp(u + 0.5, 0.0, 1.0);
    if (!re) cov *= clamp(len - u + 0.5, 0.0, 1.0);
    cov *= dash_cov(v_q.x + clamp(u, 0.0, len), v_p.z, v_p.w);
  }
  if (cov <= 0.0) discard;
  o_color = vec4(v_color.rgb, v_color.a * cov);
}
)";

// Triangles: solid (0), RGBA texture (1), alpha-mask texture (2, glyphs).
constexpr const char* kTriVs = R"(#version 330 core
layout(location = 0) in vec4 a_pos_uv;
layout(location = 1) in vec4 a_color;
layout(location = 2) in float a_mode;
uniform vec2 u_viewport;
out vec2 v_uv;
out vec4 v_color;
flat out int v_mode;
void main() {
  v_uv = a_pos_uv.zw;
  v_color = a_color;
  v_mode = int(a_mode + 0.5);
  gl_Position = vec4(a_pos_uv.x / u_viewport.x * 2.0 - 1.0, 1.0 - a_pos_uv.y / u_viewport.y * 2.0, 0.0, 1.0);
}
)";

constexpr const char* kTriFs = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
flat in int v_mode;
uniform sampler2D u_tex;
out vec4 o_color;
void main() {
  if (v_mode == 0) o_color = v_color;
  else if (v_mode == 1) o_color = texture(u_tex, v_uv) * vec4(1.0, 1.0, 1.0, v_color.a);
  else o_color = vec4(v_color.rgb, v_color.a * texture(u_tex, v_uv).r);
  if (o_color.a <= 0.0) discard;
}
)";

struct ShapeInst {
  float geom[4];
  std::uint8_t color[4];
  float p[4];
  float q[2];
};
// Shapes are expanded to 6 vertices on the CPU: llvmpipe runs instanced draws per instance (slow).
struct ShapeVert {
  ShapeInst s;
  float corner[2];
};
struct TriVert {
  float x, y, u, v;
  std::uint8_t color[4];
  float mode;
};

enum class Pipe { Shape, Tri };

struct Cmd {
  Pipe pipe;
  std::size_t first = 0, count = 0;
  int tex = -1;  // index into textures of this frame; -2 = font atlas
  bool clip = false;
  int sx = 0, sy = 0, sw = 0, sh = 0;
};

struct TexData {
  int w = 0, h = 0;
  bool smooth = true;
  std::vector<std::uint8_t> rgba;
};

GLuint compile(const GlFns& gl, GLenum type, const char* src) {
  const GLuint s = gl.glCreateShader(type);
  gl.glShaderSource(s, 1, &src, nullptr);
  gl.glCompileShader(s);
  GLint ok = 0;
  gl.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("Renderer: shader compile failed: ") + log);
  }
  return s;
}

GLuint link(const GlFns& gl, const char* vs, const char* fs) {
  const GLuint p = gl.glCreateProgram();
  const GLuint a = compile(gl, GL_VERTEX_SHADER, vs), b = compile(gl, GL_FRAGMENT_SHADER, fs);
  gl.glAttachShader(p, a);
  gl.glAttachShader(p, b);
  gl.glLinkProgram(p);
  gl.glDeleteShader(a);
  gl.glDeleteShader(b);
  GLint ok = 0;
  gl.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("Renderer: program link failed: ") + log);
  }
  return p;
}

void set_color(std::uint8_t* dst, Color c) {
  dst[0] = c.r; dst[1] = c.g; dst[2] = c.b; dst[3] = c.a;
}

// Builds the frame's geometry in pixel space, in draw order.
class Builder {
 public:
  Builder(FontAtlas& font, double tol) : font_(font), tol_(tol) {}
  std::vector<ShapeInst> shapes;
  std::vector<TriVert> tris;
  std::vector<Cmd> cmds;
  std::vector<TexData> textures;

  void begin_layer(const Layer& layer, const View& scene_view, int height) {
    screen_ = layer.space == Space::Screen;
    view_ = layer.view.value_or(scene_view);
    clip_ = layer.clip.has_value();
    if (clip_) {
      const Rect& r = *layer.clip;
      sx_ = static_cast<int>(std::floor(r.min.x()));
      sw_ = std::max(0, static_cast<int>(std::ceil(r.max.x())) - sx_);
      const int top = static_cast<int>(std::floor(r.min.y()));
      sh_ = std::max(0, static_cast<int>(std::ceil(r.max.y())) - top);
      sy_ = height - (top + sh_);
    }
  }

  void item(const Item& it) { std::visit([this](const auto& x) { add(x); }, it); }

 private:
  FontAtlas& font_;
  double tol_;

  // Reumann-Witkam simplification, O(n): a run continues while points stay within tol px of the
  // line through its anchor and the first point at least 2 tol away. Keeps first and last points.
  static std::vector<Vec2> simplify(const std::vector<Vec2>& p, double tol) {
    std::vector<Vec2> out{p.front()};
    std::size_t anchor = 0;
    while (anchor + 1 < p.size()) {
      std::size_t k = anchor + 1;
      while (k + 1 < p.size() && (p[k] - p[anchor]).norm() < 2.0 * tol) ++k;
      const Vec2 d = (p[k] - p[anchor]).normalized();
      std::size_t last = k;
      for (std::size_t m = k + 1; m < p.size(); ++m) {
        const Vec2 q = p[m] - p[anchor];
        if (std::abs(d.x() * q.y() - d.y() * q.x()) > tol || q.dot(d) < (p[last] - p[anchor]).dot(d)) break;
        last = m;
      }
      out.push_back(p[last]);
      anchor = last;
    }
    return out;
  }
  bool screen_ = false, clip_ = false;
  View view_;
  int sx_ = 0, sy_ = 0, sw_ = 0, sh_ = 0;

  Vec2 P(const Vec2& p) const { return screen_ ? p : view_.to_pixels(p); }
  double L(double r) const { return screen_ ? r : r * view_.scale_x(); }

  Cmd& cmd(Pipe pipe, int tex) {
    if (!cmds.empty()) {
      Cmd& c = cmds.back();
      if (c.pipe == pipe && c.tex == tex && c.clip == clip_ && (!clip_ || (c.sx == sx_ && c.sy == sy_ && c.sw == sw_ && c.sh == sh_)))
        return c;
    }
    Cmd c{pipe, pipe == Pipe::Shape ? shapes.size() : tris.size(), 0, tex, clip_, sx_, sy_, sw_, sh_};
    cmds.push_back(c);
    return cmds.back();
  }

  void shape(const ShapeInst& s) {
    cmd(Pipe::Shape, -1).count++;
    shapes.push_back(s);
  }

  void tri_vert(const Vec2& p, float u, float v, Color c, float mode, int tex) {
    TriVert t{static_cast<float>(p.x()), static_cast<float>(p.y()), u, v, {}, mode};
    set_color(t.color, c);
    cmd(Pipe::Tri, tex).count++;
    tris.push_back(t);
  }

  static LineStyle thin_fix(LineStyle s) {
    if (s.width_px < 1.0f) {  // sub-pixel lines: 1 px wide with proportional alpha
      s.color.a = static_cast<std::uint8_t>(std::lround(s.color.a * std::max(0.0f, s.width_px)));
      s.width_px = 1.0f;
    }
    return s;
  }

  void line_px(const Vec2& a, const Vec2& b, const LineStyle& s, float offset, int flags) {
    ShapeInst in{{static_cast<float>(a.x()), static_cast<float>(a.y()), static_cast<float>(b.x()), static_cast<float>(b.y())},
                 {},
                 {2.0f, 0.5f * s.width_px, s.dashed ? s.dash_px : 0.0f, s.gap_px},
                 {offset, static_cast<float>(flags)}};
    set_color(in.color, s.color);
    shape(in);
  }

  void polyline_px(const std::vector<Vec2>& px, LineStyle s, bool closed) {
    s = thin_fix(s);
    if (s.color.a == 0 || px.size() < 2) return;
    std::vector<Vec2> pts;
    pts.reserve(px.size() + 1);
    for (const Vec2& p : px)
      if (std::isfinite(p.x()) && std::isfinite(p.y()) && (pts.empty() || (p - pts.back()).norm() > 1e-9)) pts.push_back(p);
    if (tol_ > 0.0 && pts.size() > 2) pts = simplify(pts, tol_);
    if (closed && pts.size() > 2) pts.push_back(pts.front());
    float offset = 0.0f;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const int flags = (i > 0 || closed) ? 1 : 0;
      line_px(pts[i], pts[i + 1], s, offset, flags);
      offset += static_cast<float>((pts[i + 1] - pts[i]).norm());
    }
  }

  void add(const Disc& d) {
    if (d.color.a == 0) return;
    const Vec2 c = P(d.center);
    ShapeInst in{{static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(L(d.radius)), 0.0f}, {}, {0, 0, 0, 0}, {0, 0}};
    set_color(in.color, d.color);
    shape(in);
  }
  void add(const Circle& ci) {
    const LineStyle s = thin_fix(ci.line);
    if (s.color.a == 0) return;
    const Vec2 c = P(ci.center);
    const double r = L(ci.radius);
    float dash = 0.0f, gap = 0.0f;
    if (s.dashed && s.dash_px > 0.0f && r > 0.0) {  // a whole number of periods around the circle: no seam
      const double circ = 2.0 * 3.14159265358979 * r, period = static_cast<double>(s.dash_px) + std::max(0.0f, s.gap_px);
      const double k = std::max(1.0, std::round(circ / period)), f = circ / (k * period);
      dash = static_cast<float>(s.dash_px * f);
      gap = static_cast<float>(std::max(0.0f, s.gap_px) * f);
    }
    ShapeInst in{{static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(r), 0.0f},
                 {},
                 {1.0f, 0.5f * s.width_px, dash, gap},
                 {0, 0}};
    set_color(in.color, s.color);
    shape(in);
  }
  void add(const Polyline& pl) {
    std::vector<Vec2> px;
    px.reserve(pl.points.size());
    for (const Vec2& p : pl.points) px.push_back(P(p));
    polyline_px(px, pl.line, pl.closed);
  }
  void add(const Segment& sg) {
    const LineStyle s = thin_fix(sg.line);
    if (s.color.a == 0) return;
    line_px(P(sg.a), P(sg.b), s, 0.0f, 0);
  }
  void add(const Arrow& ar) {
    const Vec2 a = P(ar.from), b = P(ar.to);
    const Vec2 d = b - a;
    const double len = d.norm();
    if (len < 1e-9 || ar.line.color.a == 0) return;
    const Vec2 t = d / len, n(-t.y(), t.x());
    const double head = std::min<double>(ar.head_px, len);
    const Vec2 base = b - t * head;
    const LineStyle s = thin_fix(ar.line);
    line_px(a, b - t * (0.8 * head), s, 0.0f, 0);
    const Vec2 l = base + n * (0.45 * head), r = base - n * (0.45 * head);
    ShapeInst in{{static_cast<float>(b.x()), static_cast<float>(b.y()), static_cast<float>(l.x()), static_cast<float>(l.y())},
                 {},
                 {3.0f, static_cast<float>(r.x()), static_cast<float>(r.y()), 0.0f},
                 {0, 0}};
    set_color(in.color, s.color);
    shape(in);
  }
  void add(const Polygon& pg) {
    if (pg.fill.a > 0) {
      const std::vector<int> idx = triangulate(pg.points);
      for (const int k : idx) tri_vert(P(pg.points[static_cast<std::size_t>(k)]), 0, 0, pg.fill, 0, -1);
      if (!idx.empty()) fringe(pg);
    }
    if (pg.outline.width_px > 0 && pg.outline.color.a > 0) add(Polyline{pg.points, pg.outline, true});
  }
  // The aliased fill covers exactly the pixels whose centre is inside; each boundary edge adds the
  // coverage of the pixels just outside it (centre within half a pixel), which antialiases the edge.
  void fringe(const Polygon& pg) {
    std::vector<Vec2> px;
    px.reserve(pg.points.size());
    for (const Vec2& p : pg.points) px.push_back(P(p));
    double area = 0.0;
    for (std::size_t i = 0; i < px.size(); ++i) {
      const Vec2& a = px[i];
      const Vec2& b = px[(i + 1) % px.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    for (std::size_t i = 0; i < px.size(); ++i) {
      Vec2 a = px[i], b = px[(i + 1) % px.size()];
      if ((b - a).norm() < 1e-9) continue;
      if (area > 0) std::swap(a, b);  // the quad's +v side (left normal in pixel space) must point outside
      ShapeInst in{{static_cast<float>(a.x()), static_cast<float>(a.y()), static_cast<float>(b.x()), static_cast<float>(b.y())},
                   {},
                   {4.0f, 0.0f, 0.0f, 0.0f},
                   {0.0f, 0.0f}};
      set_color(in.color, pg.fill);
      shape(in);
    }
  }
  void add(const ScalarImage& im) {
    if (im.nx < 1 || im.ny < 1 || im.values.size() != static_cast<std::size_t>(im.nx) * im.ny) {
      throw std::invalid_argument("ScalarImage: values has " + std::to_string(im.values.size()) + " entries, expected " +
                                  std::to_string(im.nx) + " x " + std::to_string(im.ny));
    }
    double lo = im.vmin, hi = im.vmax;
    if (!(lo < hi)) {
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (const float v : im.values)
        if (std::isfinite(v)) { lo = std::min<double>(lo, v); hi = std::max<double>(hi, v); }
      if (!(lo < hi)) { lo = std::isfinite(lo) ? lo - 0.5 : 0.0; hi = lo + 1.0; }
    }
    TexData td{im.nx, im.ny, im.smooth, std::vector<std::uint8_t>(im.values.size() * 4)};
    for (std::size_t i = 0; i < im.values.size(); ++i) {
      const float v = im.values[i];
      Color c = std::isfinite(v) ? colormap(im.colormap, (v - lo) / (hi - lo)) : Color{0, 0, 0, 0};
      if (c.a) c.a = im.alpha;
      set_color(&td.rgba[i * 4], c);
    }
    textures.push_back(std::move(td));
    const int tex = static_cast<int>(textures.size()) - 1;
    const Vec2 p00 = P(im.rect.min), p11 = P(im.rect.max);
    const Vec2 p10(p11.x(), p00.y()), p01(p00.x(), p11.y());
    const Color c{255, 255, 255, 255};
    tri_vert(p00, 0, 0, c, 1, tex); tri_vert(p10, 1, 0, c, 1, tex); tri_vert(p11, 1, 1, c, 1, tex);
    tri_vert(p00, 0, 0, c, 1, tex); tri_vert(p11, 1, 1, c, 1, tex); tri_vert(p01, 0, 1, c, 1, tex);
    const LineStyle cs = thin_fix(im.contour_line);
    for (const double level : im.contour_levels) {
      for (const auto& [a, b] : contour_segments(im, level)) line_px(P(a), P(b), cs, 0.0f, 3);
    }
  }
  void add(const Text& t) {
    if (t.text.empty() || t.color.a == 0) return;
    for (const GlyphQuad& q : font_.layout(t, P(t.pos))) {
      tri_vert(q.corner[0], q.u0, q.v0, t.color, 2, -2);
      tri_vert(q.corner[1], q.u1, q.v0, t.color, 2, -2);
      tri_vert(q.corner[2], q.u1, q.v1, t.color, 2, -2);
      tri_vert(q.corner[0], q.u0, q.v0, t.color, 2, -2);
      tri_vert(q.corner[2], q.u1, q.v1, t.color, 2, -2);
      tri_vert(q.corner[3], q.u0, q.v1, t.color, 2, -2);
    }
  }
};

}  // namespace

struct Renderer::Impl {
  OsMesaContext ctx;
  FontAtlas font;
  GLuint shape_prog = 0, tri_prog = 0;
  GLuint shape_vao = 0, tri_vao = 0, shape_vbo = 0, tri_vbo = 0, atlas_tex = 0;
  GLint shape_vp = -1, tri_vp = -1, tri_tex = -1;
  RenderStats stats;

  Impl(const RendererDef& d) : ctx(d.width, d.height), font(d.font_path) {
    const GlFns& gl = ctx.gl();
    shape_prog = link(gl, kShapeVs, kShapeFs);
    tri_prog = link(gl, kTriVs, kTriFs);
    shape_vp = gl.glGetUniformLocation(shape_prog, "u_viewport");
    tri_vp = gl.glGetUniformLocation(tri_prog, "u_viewport");
    tri_tex = gl.glGetUniformLocation(tri_prog, "u_tex");
    gl.glGenVertexArrays(1, &shape_vao);
    gl.glGenVertexArrays(1, &tri_vao);
    gl.glGenBuffers(1, &shape_vbo);
    gl.glGenBuffers(1, &tri_vbo);
    gl.glGenTextures(1, &atlas_tex);
    gl.glBindTexture(GL_TEXTURE_2D, atlas_tex);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    // Triangle VAO layout is fixed; the shape VAO is re-pointed per command (base instance).
    gl.glBindVertexArray(tri_vao);
    gl.glBindBuffer(GL_ARRAY_BUFFER, tri_vbo);
    gl.glEnableVertexAttribArray(0);
    gl.glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(TriVert), reinterpret_cast<void*>(offsetof(TriVert, x)));
    gl.glEnableVertexAttribArray(1);
    gl.glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(TriVert), reinterpret_cast<void*>(offsetof(TriVert, color)));
    gl.glEnableVertexAttribArray(2);
    gl.glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(TriVert), reinterpret_cast<void*>(offsetof(TriVert, mode)));
    gl.glBindVertexArray(shape_vao);
    gl.glBindBuffer(GL_ARRAY_BUFFER, shape_vbo);
    auto off = [](std::size_t o) { return reinterpret_cast<void*>(o); };
    for (GLuint a = 0; a < 5; ++a) gl.glEnableVertexAttribArray(a);
    gl.glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(ShapeVert), off(offsetof(ShapeVert, s) + offsetof(ShapeInst, geom)));
    gl.glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ShapeVert), off(offsetof(ShapeVert, s) + offsetof(ShapeInst, color)));
    gl.glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(ShapeVert), off(offsetof(ShapeVert, s) + offsetof(ShapeInst, p)));
    gl.glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, sizeof(ShapeVert), off(offsetof(ShapeVert, s) + offsetof(ShapeInst, q)));
    gl.glVertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, sizeof(ShapeVert), off(offsetof(ShapeVert, corner)));
    gl.glBindVertexArray(0);
  }

  ~Impl() {
    ctx.make_current();
    const GlFns& gl = ctx.gl();
    gl.glDeleteTextures(1, &atlas_tex);
    gl.glDeleteBuffers(1, &shape_vbo);
    gl.glDeleteBuffers(1, &tri_vbo);
    gl.glDeleteVertexArrays(1, &shape_vao);
    gl.glDeleteVertexArrays(1, &tri_vao);
    gl.glDeleteProgram(shape_prog);
    gl.glDeleteProgram(tri_prog);
  }

  Image render(const Scene& scene, const RendererDef& def) {
    const int w = scene.width > 0 ? scene.width : def.width;
    const int h = scene.height > 0 ? scene.height : def.height;
    ctx.resize(w, h);
    ctx.make_current();
    const GlFns& gl = ctx.gl();

    const auto t0 = std::chrono::steady_clock::now();
    Builder b(font, def.polyline_tolerance_px);
    for (const Layer& layer : scene.layers) {
      b.begin_layer(layer, scene.view, h);
      for (const Item& it : layer.items) b.item(it);
    }

    const auto t1 = std::chrono::steady_clock::now();
    gl.glViewport(0, 0, w, h);
    gl.glDisable(GL_SCISSOR_TEST);
    gl.glDisable(GL_DITHER);  // exact colours
    gl.glClearColor(scene.clear.r / 255.0f, scene.clear.g / 255.0f, scene.clear.b / 255.0f, scene.clear.a / 255.0f);
    gl.glClear(GL_COLOR_BUFFER_BIT);
    gl.glEnable(GL_BLEND);
    gl.glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.glActiveTexture(GL_TEXTURE0);
    if (font.dirty()) {
      gl.glBindTexture(GL_TEXTURE_2D, atlas_tex);
      gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, font.atlas_size(), font.atlas_size(), 0, GL_RED, GL_UNSIGNED_BYTE,
                      font.bitmap().data());
      font.clear_dirty();
    }
    std::vector<GLuint> texs(b.textures.size(), 0);
    if (!texs.empty()) gl.glGenTextures(static_cast<GLsizei>(texs.size()), texs.data());
    for (std::size_t i = 0; i < texs.size(); ++i) {
      const TexData& t = b.textures[i];
      gl.glBindTexture(GL_TEXTURE_2D, texs[i]);
      const GLint f = t.smooth ? GL_LINEAR : GL_NEAREST;
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, f);
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, f);
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.w, t.h, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
    }

    static constexpr float kCorners[6][2] = {{-1, -1}, {1, -1}, {-1, 1}, {-1, 1}, {1, -1}, {1, 1}};
    // The 6 corners of every quad are written straight into the mapped buffer: no CPU-side copy of
    // the vertices (36 MB for a 10 000-agent frame) next to the driver's.
    const auto shape_bytes = static_cast<GLsizeiptr>(b.shapes.size() * 6 * sizeof(ShapeVert));
    gl.glBindBuffer(GL_ARRAY_BUFFER, shape_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, shape_bytes, nullptr, GL_STREAM_DRAW);
    if (shape_bytes > 0) {
      auto* verts = static_cast<ShapeVert*>(
          gl.glMapBufferRange(GL_ARRAY_BUFFER, 0, shape_bytes, GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_BUFFER_BIT));
      if (!verts) throw std::runtime_error("Renderer: glMapBufferRange failed for " + std::to_string(shape_bytes) + " bytes");
      for (std::size_t i = 0; i < b.shapes.size(); ++i)
        for (std::size_t k = 0; k < 6; ++k) verts[i * 6 + k] = {b.shapes[i], {kCorners[k][0], kCorners[k][1]}};
      gl.glUnmapBuffer(GL_ARRAY_BUFFER);
    }
    gl.glBindBuffer(GL_ARRAY_BUFFER, tri_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.tris.size() * sizeof(TriVert)), b.tris.data(), GL_STREAM_DRAW);

    gl.glUseProgram(shape_prog);
    gl.glUniform2f(shape_vp, static_cast<float>(w), static_cast<float>(h));
    gl.glUseProgram(tri_prog);
    gl.glUniform2f(tri_vp, static_cast<float>(w), static_cast<float>(h));
    gl.glUniform1i(tri_tex, 0);

    for (const Cmd& c : b.cmds) {
      if (c.count == 0) continue;
      if (c.clip) {
        gl.glEnable(GL_SCISSOR_TEST);
        gl.glScissor(c.sx, c.sy, c.sw, c.sh);
      } else {
        gl.glDisable(GL_SCISSOR_TEST);
      }
      if (c.pipe == Pipe::Shape) {
        gl.glUseProgram(shape_prog);
        gl.glBindVertexArray(shape_vao);
        gl.glDrawArrays(GL_TRIANGLES, static_cast<GLint>(c.first * 6), static_cast<GLsizei>(c.count * 6));
      } else {
        gl.glUseProgram(tri_prog);
        gl.glBindVertexArray(tri_vao);
        gl.glBindTexture(GL_TEXTURE_2D, c.tex == -2 ? atlas_tex : c.tex >= 0 ? texs[static_cast<std::size_t>(c.tex)] : 0);
        gl.glDrawArrays(GL_TRIANGLES, static_cast<GLint>(c.first), static_cast<GLsizei>(c.count));
      }
    }
    gl.glBindVertexArray(0);
    Image img = ctx.read_rgba();
    if (!texs.empty()) gl.glDeleteTextures(static_cast<GLsizei>(texs.size()), texs.data());
    const auto t2 = std::chrono::steady_clock::now();
    stats.shapes = b.shapes.size();
    stats.triangles = b.tris.size() / 3;
    stats.draw_calls = b.cmds.size();
    stats.build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    stats.gl_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    return img;
  }
};

Renderer::Renderer(RendererDef def) : def_(std::move(def)), impl_(std::make_unique<Impl>(def_)) {}
Renderer::~Renderer() = default;

Image Renderer::render(const Scene& scene) { return impl_->render(scene, def_); }

std::string Renderer::gl_info() const {
  return impl_->ctx.gl_version() + (impl_->ctx.core_profile() ? " (core)" : " (compat)");
}

const RenderStats& Renderer::last_stats() const { return impl_->stats; }

TextMetrics Renderer::measure_text(const std::string& text, float size_px) { return impl_->font.measure(text, size_px); }

}  // namespace flockbox::render
