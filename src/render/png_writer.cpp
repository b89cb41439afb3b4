#include "render/png_writer.hpp"

#include "io/atomic_file.hpp"

#include <libdeflate.h>
#include <png.h>
#include <zlib.h>

#include <cstdlib>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <stdexcept>

namespace flockbox::render {

PngDef DefaultPngDef() { return PngDef{}; }

namespace {

[[noreturn]] void png_error_fn(png_structp png, png_const_charp msg) {
  auto* err = static_cast<std::string*>(png_get_error_ptr(png));
  if (err) *err = msg;
  png_longjmp(png, 1);
}
void png_warn_fn(png_structp, png_const_charp) {}

void write_mem(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void flush_mem(png_structp) {}

void validate(const Image& img, const PngMetadata& meta) {
  if (img.width < 1 || img.height < 1 || img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * 4) {
    throw std::invalid_argument("encode_png: image " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                " with " + std::to_string(img.pixels.size()) + " bytes (need w*h*4)");
  }
  for (const auto& [k, v] : meta) {
    if (k.empty() || k.size() > 79) throw std::invalid_argument("encode_png: tEXt key '" + k + "' must have 1..79 chars");
  }
}

// libpng's longjmp error model: no C++ objects with destructors live in the setjmp frames.
struct EncodeBuffers {
  std::vector<png_text> texts;
  std::vector<png_bytep> rows;
  bool opaque = false;  // every alpha is 255: written as RGB (a quarter less to filter and deflate)
};

// read_png gives every RGB pixel alpha 255 again, so dropping an all-255 alpha channel is lossless.
bool all_opaque(const Image& img) {
  const std::uint8_t* p = img.pixels.data();
  const std::size_t n = img.pixels.size();
  std::uint8_t acc = 0xFF;
  for (std::size_t i = 3; i < n; i += 4) acc &= p[i];
  return acc == 0xFF;
}

int png_filter_mask(PngFilter f) {
  switch (f) {
    case PngFilter::kNone: return PNG_FILTER_NONE;
    case PngFilter::kSub: return PNG_FILTER_SUB;
    case PngFilter::kUp: return PNG_FILTER_UP;
    case PngFilter::kPaeth: return PNG_FILTER_PAETH;
    case PngFilter::kAdaptive: return PNG_ALL_FILTERS;
  }
  return PNG_FILTER_UP;
}

bool encode_raw(const Image& img, EncodeBuffers* b, const PngDef& def, std::vector<std::uint8_t>* out, std::string* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn, png_warn_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, write_mem, flush_mem);
  png_set_compression_level(png, def.compression_level);
  png_set_compression_strategy(png, def.strategy == PngStrategy::kRle ? Z_RLE : Z_DEFAULT_STRATEGY);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, png_filter_mask(def.filter));
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height), 8,
               b->opaque ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  if (!b->texts.empty()) png_set_text(png, info, b->texts.data(), static_cast<int>(b->texts.size()));
  png_set_rows(png, info, b->rows.data());
  png_write_png(png, info, b->opaque ? PNG_TRANSFORM_STRIP_FILLER_AFTER : PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// --- libdeflate encoder: the PNG chunks written here, the zlib stream by libdeflate ---

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

void put_chunk(std::vector<std::uint8_t>& out, const char (&type)[5], const std::uint8_t* data, std::size_t n) {
  put_u32(out, static_cast<std::uint32_t>(n));
  const std::size_t at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_u32(out, libdeflate_crc32(0, out.data() + at, n + 4));  // over type and data
}

std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? a : (pb <= pc ? b : c));
}

// Filter type byte + filtered row, for every row (the previous row of row 0 is zeros, as the spec says).
void filter_rows(const Image& img, int bpp, PngFilter filter, std::vector<std::uint8_t>& raw) {
  const std::size_t w = static_cast<std::size_t>(img.width), stride = w * static_cast<std::size_t>(bpp);
  raw.resize((stride + 1) * static_cast<std::size_t>(img.height));
  std::vector<std::uint8_t> cur(stride), prev(stride, 0);
  const std::uint8_t type = filter == PngFilter::kSub ? 1 : filter == PngFilter::kUp ? 2 : filter == PngFilter::kPaeth ? 4 : 0;
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t* src = img.pixels.data() + static_cast<std::size_t>(y) * w * 4;
    if (bpp == 4) {
      std::memcpy(cur.data(), src, stride);
    } else {
      for (std::size_t x = 0; x < w; ++x) {
        cur[3 * x] = src[4 * x];
        cur[3 * x + 1] = src[4 * x + 1];
        cur[3 * x + 2] = src[4 * x + 2];
      }
    }
    std::uint8_t* o = raw.data() + static_cast<std::size_t>(y) * (stride + 1);
    *o++ = type;
    const auto b = static_cast<std::size_t>(bpp);
    switch (filter) {
      case PngFilter::kSub:
        for (std::size_t i = 0; i < stride; ++i) o[i] = static_cast<std::uint8_t>(cur[i] - (i >= b ? cur[i - b] : 0));
        break;
      case PngFilter::kUp:
        for (std::size_t i = 0; i < stride; ++i) o[i] = static_cast<std::uint8_t>(cur[i] - prev[i]);
        break;
      case PngFilter::kPaeth:
        for (std::size_t i = 0; i < stride; ++i)
          o[i] = static_cast<std::uint8_t>(cur[i] - paeth(i >= b ? cur[i - b] : 0, prev[i], i >= b ? prev[i - b] : 0));
        break;
      default:
        std::memcpy(o, cur.data(), stride);
    }
    cur.swap(prev);
  }
}

// Kept per thread between frames: fresh multi-megabyte buffers cost a page fault per 4 KiB every frame
// (glibc hands them back to the kernel on free), about as much as the deflate itself.
struct DeflateScratch {
  std::vector<std::uint8_t> raw, idat;
  libdeflate_compressor* compressor = nullptr;
  int level = -1;
  ~DeflateScratch() { libdeflate_free_compressor(compressor); }
  libdeflate_compressor* at_level(int l) {
    if (l != level) {
      libdeflate_free_compressor(compressor);
      compressor = libdeflate_alloc_compressor(l);
      level = compressor ? l : -1;
    }
    return compressor;
  }
};

std::vector<std::uint8_t> encode_libdeflate(const Image& img, const PngMetadata& meta, const PngDef& def, bool opaque) {
  const int bpp = opaque ? 3 : 4;
  thread_local DeflateScratch scratch;
  std::vector<std::uint8_t>& raw = scratch.raw;
  std::vector<std::uint8_t>& idat = scratch.idat;
  filter_rows(img, bpp, def.filter, raw);
  libdeflate_compressor* c = scratch.at_level(def.compression_level);
  if (!c) throw std::runtime_error("encode_png: libdeflate could not allocate a level-" + std::to_string(def.compression_level) + " compressor");
  idat.resize(libdeflate_zlib_compress_bound(c, raw.size()));
  const std::size_t z = libdeflate_zlib_compress(c, raw.data(), raw.size(), idat.data(), idat.size());
  if (z == 0) throw std::runtime_error("encode_png: libdeflate failed");

  static constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::vector<std::uint8_t> out(std::begin(kSignature), std::end(kSignature));
  out.reserve(z + 256);
  std::vector<std::uint8_t> ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(img.width));
  put_u32(ihdr, static_cast<std::uint32_t>(img.height));
  ihdr.insert(ihdr.end(), {8, static_cast<std::uint8_t>(opaque ? 2 : 6), 0, 0, 0});  // depth, RGB(A), deflate, filter 0, no interlace
  put_chunk(out, "IHDR", ihdr.data(), ihdr.size());
  for (const auto& [k, v] : meta) {  // tEXt: key, NUL, text (as libpng writes them, before the image data)
    std::vector<std::uint8_t> t(k.begin(), k.end());
    t.push_back(0);
    t.insert(t.end(), v.begin(), v.end());
    put_chunk(out, "tEXt", t.data(), t.size());
  }
  put_chunk(out, "IDAT", idat.data(), z);
  put_chunk(out, "IEND", nullptr, 0);
  return out;
}

struct ReadResult {
  Image img;
  PngMetadata text;
  std::vector<png_bytep> rows;  // here, not on read_raw's frame (longjmp)
};

bool read_raw(std::FILE* f, ReadResult* res, std::string* err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn, png_warn_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const png_byte ct = png_get_color_type(png, info);
  if (png_get_bit_depth(png, info) == 16) png_set_strip_16(png);
  if (ct == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (ct == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
  png_set_filler(png, 0xFF, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  const auto w = static_cast<int>(png_get_image_width(png, info)), h = static_cast<int>(png_get_image_height(png, info));
  res->img.width = w;
  res->img.height = h;
  res->img.pixels.assign(static_cast<std::size_t>(w) * h * 4, 0);
  res->rows.resize(static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) res->rows[static_cast<std::size_t>(y)] = res->img.pixels.data() + static_cast<std::size_t>(y) * w * 4;
  png_read_image(png, res->rows.data());
  png_read_end(png, info);
  png_textp text = nullptr;
  const int n = png_get_text(png, info, &text, nullptr);
  for (int i = 0; i < n; ++i) res->text.emplace_back(text[i].key, std::string(text[i].text, text[i].text_length));
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

ReadResult read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("read_png: cannot open '" + path + "': " + std::strerror(errno));
  ReadResult res;
  std::string err;
  const bool ok = read_raw(f, &res, &err);
  std::fclose(f);
  if (!ok) throw std::runtime_error("read_png: '" + path + "': " + (err.empty() ? "libpng failure" : err));
  return res;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& img, const PngMetadata& meta, const PngDef& def) {
  validate(img, meta);
  const bool deflate = def.encoder == PngEncoder::kLibdeflate;
  const int max_level = deflate ? 12 : 9;
  if (def.compression_level < 0 || def.compression_level > max_level)
    throw std::invalid_argument("encode_png: compression level " + std::to_string(def.compression_level) + " not in 0.." +
                                std::to_string(max_level) + (deflate ? " (libdeflate)" : " (zlib)"));
  if (deflate && def.filter == PngFilter::kAdaptive)
    throw std::invalid_argument("encode_png: the adaptive filter choice needs encoder libpng");
  const bool opaque = def.drop_opaque_alpha && all_opaque(img);
  if (deflate) return encode_libdeflate(img, meta, def, opaque);
  std::vector<std::uint8_t> out;
  out.reserve(img.pixels.size() / 4 + 1024);
  EncodeBuffers b;
  b.opaque = opaque;
  b.texts.resize(meta.size());
  for (std::size_t i = 0; i < meta.size(); ++i) {
    b.texts[i].compression = PNG_TEXT_COMPRESSION_NONE;
    b.texts[i].key = const_cast<char*>(meta[i].first.c_str());
    b.texts[i].text = const_cast<char*>(meta[i].second.c_str());
    b.texts[i].text_length = meta[i].second.size();
  }
  b.rows.resize(static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y)
    b.rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(img.pixels.data() + static_cast<std::size_t>(y) * img.width * 4);
  std::string err;
  if (!encode_raw(img, &b, def, &out, &err)) throw std::runtime_error("encode_png: " + err);
  return out;
}

void write_png(const std::string& path, const Image& img, const PngMetadata& meta, const PngDef& def) {
  const std::vector<std::uint8_t> bytes = encode_png(img, meta, def);
  // No fsync: the rename alone keeps a killed run from leaving a half PNG under the final name, and a
  // run's frames live in its staging folder until the whole folder is swapped in (io/staged_folder.hpp).
  // An fsync per frame only made every frame wait for the disk.
  try {
    write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                      AtomicWriteOptions{.fsync = false, .create_parents = false});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("write_png: ") + e.what());
  }
}

Image read_png(const std::string& path) { return read_file(path).img; }
PngMetadata read_png_text(const std::string& path) { return read_file(path).text; }

}  // namespace flockbox::render
