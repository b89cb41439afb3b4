#pragma once
// PNG I/O with libpng. Output is deterministic: fixed zlib level and filter, no time chunk.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/image.hpp"

namespace flockbox::render {

/// tEXt key/value pairs (keys 1..79 Latin-1 chars), e.g. {"scenario", "..."}, {"seed", "7"}.
using PngMetadata = std::vector<std::pair<std::string, std::string>>;

struct PngDef {
  int compression_level = 3;  ///< zlib 0..9
  bool all_filters = false;   ///< libpng's adaptive filter choice (smaller, ~2x slower); else Paeth only
};
PngDef DefaultPngDef();

/// Encodes to memory. Throws std::invalid_argument for a malformed image or key.
std::vector<std::uint8_t> encode_png(const Image& img, const PngMetadata& meta = {}, const PngDef& def = DefaultPngDef());
/// Atomic write: `<path>.tmp` then rename. Throws std::runtime_error with the path and strerror.
void write_png(const std::string& path, const Image& img, const PngMetadata& meta = {}, const PngDef& def = DefaultPngDef());
/// Reads any 8/16-bit PNG as RGBA8. Throws std::runtime_error with the path.
Image read_png(const std::string& path);
/// The tEXt/zTXt/iTXt chunks of a PNG, in file order.
PngMetadata read_png_text(const std::string& path);

}  // namespace flockbox::render
