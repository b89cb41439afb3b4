#pragma once
// FreeType text: a glyph atlas (R8 bitmap, shelf-packed, grown on demand) and layout of Text items
// into textured quads in pixel space. No GL here; the renderer uploads the atlas.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "render/scene.hpp"

namespace flockbox::render {

inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// One glyph: corners in px (top-left, top-right, bottom-right, bottom-left) and atlas uv rect.
struct GlyphQuad {
  Vec2 corner[4];
  float u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

struct TextMetrics {
  double width = 0.0;      ///< advance width, px
  double ascender = 0.0;   ///< above baseline, px (> 0)
  double descender = 0.0;  ///< below baseline, px (< 0)
};

/// Decodes UTF-8 into code points (invalid bytes → U+FFFD).
std::vector<char32_t> decode_utf8(std::string_view s);

class FontAtlas {
 public:
  /// Throws std::runtime_error naming the path if the font cannot be opened.
  explicit FontAtlas(const std::string& font_path = kDefaultFontPath, int atlas_size = 1024);
  ~FontAtlas();
  FontAtlas(const FontAtlas&) = delete;
  FontAtlas& operator=(const FontAtlas&) = delete;

  TextMetrics measure(std::string_view utf8, float size_px);
  /// Quads for `text` anchored at `anchor_px` (pixel space).
  std::vector<GlyphQuad> layout(const Text& text, const Vec2& anchor_px);

  int atlas_size() const { return size_; }
  const std::vector<std::uint8_t>& bitmap() const { return bitmap_; }  ///< (size x size), R8
  bool dirty() const { return dirty_; }
  void clear_dirty() { dirty_ = false; }
  const std::string& font_path() const { return path_; }

 private:
  struct Glyph {
    int x = 0, y = 0, w = 0, h = 0;  // atlas rect
    int left = 0, top = 0;           // bitmap bearing, px
    double advance = 0.0;            // px
  };
  const Glyph& glyph(int size_px, char32_t cp);
  void set_size(int size_px);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  int size_;
  std::vector<std::uint8_t> bitmap_;
  bool dirty_ = true;
  int pen_x_ = 1, pen_y_ = 1, shelf_h_ = 0;
  int current_size_ = -1;
  std::map<std::pair<int, char32_t>, Glyph> glyphs_;
};

}  // namespace flockbox::render
