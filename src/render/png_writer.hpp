#pragma once
// PNG I/O: written with libdeflate (or libpng), read with libpng. Output is deterministic: fixed level and
// filter, no time chunk.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/image.hpp"

namespace flockbox::render {

/// tEXt key/value pairs (keys 1..79 Latin-1 chars), e.g. {"scenario", "..."}, {"seed", "7"}.
using PngMetadata = std::vector<std::pair<std::string, std::string>>;

/// Who deflates: libdeflate (whole-buffer, several times faster than zlib at the same size) writes the
/// chunks itself; libpng + zlib is the reference encoder (tests check both decode to the same pixels).
enum class PngEncoder { kLibdeflate, kLibpng };
/// Row filter (PNG spec, "Filtering"), one for every row; kAdaptive is libpng's per-row choice (libpng only).
enum class PngFilter { kNone, kSub, kUp, kPaeth, kAdaptive };
/// zlib strategy (libpng only); kRle matches runs only.
enum class PngStrategy { kDefault, kRle };

/// Encoder settings. Every choice is lossless: the decoded pixels are the same whatever is picked; only
/// the file size and the encode time change (bench/bench_render.cpp prints them side by side).
struct PngDef {
  PngEncoder encoder = PngEncoder::kLibdeflate;
  int compression_level = 1;                   ///< libdeflate 0..12, zlib 0..9
  PngFilter filter = PngFilter::kSub;          ///< fastest and smaller than Up on frames (bench_render)
  PngStrategy strategy = PngStrategy::kDefault;
  /// An image whose alphas are all 255 is written as RGB (read_png gives it alpha 255 again).
  bool drop_opaque_alpha = true;
};
PngDef DefaultPngDef();

/// Encodes to memory. Throws std::invalid_argument for a malformed image or key.
std::vector<std::uint8_t> encode_png(const Image& img, const PngMetadata& meta = {}, const PngDef& def = DefaultPngDef());
/// Atomic write through io/atomic_file (a fresh exclusive temporary, then rename; no fsync: atomic against a kill, not a power cut). Throws std::runtime_error with the path and strerror.
void write_png(const std::string& path, const Image& img, const PngMetadata& meta = {}, const PngDef& def = DefaultPngDef());
/// Reads any 8/16-bit PNG as RGBA8. Throws std::runtime_error with the path.
Image read_png(const std::string& path);
/// The tEXt/zTXt/iTXt chunks of a PNG, in file order.
PngMetadata read_png_text(const std::string& path);

}  // namespace flockbox::render
