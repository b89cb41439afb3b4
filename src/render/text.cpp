#include "render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace flockbox::render {

struct FontAtlas::Impl {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~Impl() {
    if (face) FT_Done_Face(face);
    if (lib) FT_Done_FreeType(lib);
  }
};

std::vector<char32_t> decode_utf8(std::string_view s) {
  std::vector<char32_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int n = 0;
    char32_t cp = 0;
    if (c < 0x80) { cp = c; n = 0; }
    else if ((c >> 5) == 0x6) { cp = c & 0x1F; n = 1; }
    else if ((c >> 4) == 0xE) { cp = c & 0x0F; n = 2; }
    else if ((c >> 3) == 0x1E) { cp = c & 0x07; n = 3; }
    else { out.push_back(0xFFFD); ++i; continue; }
    if (i + static_cast<std::size_t>(n) >= s.size()) { out.push_back(0xFFFD); break; }
    bool ok = true;
    for (int k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cc >> 6) != 0x2) { ok = false; break; }
      cp = (cp << 6) | (cc & 0x3F);
    }
    if (!ok) { out.push_back(0xFFFD); ++i; continue; }
    out.push_back(cp);
    i += static_cast<std::size_t>(n) + 1;
  }
  return out;
}

FontAtlas::FontAtlas(const std::string& font_path, int atlas_size)
    : impl_(std::make_unique<Impl>()), path_(font_path), size_(atlas_size),
      bitmap_(static_cast<std::size_t>(atlas_size) * atlas_size, 0) {
  if (atlas_size < 64 || atlas_size > 8192) throw std::invalid_argument("FontAtlas: atlas size " + std::to_string(atlas_size));
  if (FT_Init_FreeType(&impl_->lib)) throw std::runtime_error("FontAtlas: FT_Init_FreeType failed");
  if (FT_New_Face(impl_->lib, font_path.c_str(), 0, &impl_->face)) {
    throw std::runtime_error("FontAtlas: cannot open font '" + font_path + "'");
  }
}

FontAtlas::~FontAtlas() = default;

void FontAtlas::set_size(int size_px) {
  if (size_px == current_size_) return;
  FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(size_px));
  current_size_ = size_px;
}

const FontAtlas::Glyph& FontAtlas::glyph(int size_px, char32_t cp) {
  const auto key = std::make_pair(size_px, cp);
  if (auto it = glyphs_.find(key); it != glyphs_.end()) return it->second;
  set_size(size_px);
  FT_Face f = impl_->face;
  Glyph g;
  if (FT_Load_Char(f, cp, FT_LOAD_RENDER) == 0) {
    const FT_Bitmap& bm = f->glyph->bitmap;
    g.w = static_cast<int>(bm.width);
    g.h = static_cast<int>(bm.rows);
    g.left = f->glyph->bitmap_left;
    g.top = f->glyph->bitmap_top;
    g.advance = f->glyph->advance.x / 64.0;
    if (g.w > 0 && g.h > 0) {
      if (pen_x_ + g.w + 1 > size_) { pen_x_ = 1; pen_y_ += shelf_h_ + 1; shelf_h_ = 0; }
      if (pen_y_ + g.h + 1 > size_) throw std::runtime_error("FontAtlas: atlas full (" + std::to_string(size_) + " px)");
      g.x = pen_x_;
      g.y = pen_y_;
      for (int r = 0; r < g.h; ++r) {
        const unsigned char* src = bm.buffer + static_cast<std::ptrdiff_t>(r) * bm.pitch;
        std::memcpy(&bitmap_[static_cast<std::size_t>(g.y + r) * size_ + g.x], src, static_cast<std::size_t>(g.w));
      }
      pen_x_ += g.w + 1;
      shelf_h_ = std::max(shelf_h_, g.h);
      dirty_ = true;
    }
  }
  return glyphs_.emplace(key, g).first->second;
}

namespace {
int size_key(float size_px) { return std::clamp(static_cast<int>(std::lround(size_px)), 1, 512); }
}  // namespace

TextMetrics FontAtlas::measure(std::string_view utf8, float size_px) {
  const int sz = size_key(size_px);
  TextMetrics m;
  for (const char32_t cp : decode_utf8(utf8)) m.width += glyph(sz, cp).advance;
  set_size(sz);
  m.ascender = impl_->face->size->metrics.ascender / 64.0;
  m.descender = impl_->face->size->metrics.descender / 64.0;
  return m;
}

std::vector<GlyphQuad> FontAtlas::layout(const Text& t, const Vec2& anchor_px) {
  const TextMetrics m = measure(t.text, t.size_px);
  const int sz = size_key(t.size_px);
  double x = 0.0, base = 0.0;  // local: x right, y down, relative to anchor
  if (t.halign == HAlign::Center) x = -std::round(0.5 * m.width);
  if (t.halign == HAlign::Right) x = -std::round(m.width);
  switch (t.valign) {
    case VAlign::Top: base = std::round(m.ascender); break;
    case VAlign::Middle: base = std::round(0.5 * (m.ascender + m.descender)); break;
    case VAlign::Bottom: base = std::round(m.descender); break;
    case VAlign::Baseline: break;
  }
  const double th = t.rotation_deg * 3.14159265358979323846 / 180.0;
  const double c = std::cos(th), s = std::sin(th);
  const Vec2 a(std::round(anchor_px.x()), std::round(anchor_px.y()));
  auto place = [&](double lx, double ly) { return Vec2(a.x() + lx * c + ly * s, a.y() - lx * s + ly * c); };
  std::vector<GlyphQuad> out;
  const double inv = 1.0 / size_;
  for (const char32_t cp : decode_utf8(t.text)) {
    const Glyph& g = glyph(sz, cp);
    if (g.w > 0 && g.h > 0) {
      const double x0 = x + g.left, y0 = base - g.top, x1 = x0 + g.w, y1 = y0 + g.h;
      GlyphQuad q;
      q.corner[0] = place(x0, y0);
      q.corner[1] = place(x1, y0);
      q.corner[2] = place(x1, y1);
      q.corner[3] = place(x0, y1);
      q.u0 = static_cast<float>(g.x * inv);
      q.v0 = static_cast<float>(g.y * inv);
      q.u1 = static_cast<float>((g.x + g.w) * inv);
      q.v1 = static_cast<float>((g.y + g.h) * inv);
      out.push_back(q);
    }
    x += g.advance;
  }
  return out;
}

}  // namespace flockbox::render
