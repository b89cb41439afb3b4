#include "render/png_writer.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <unistd.h>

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
};

bool encode_raw(const Image& img, EncodeBuffers* b, int level, int filters, std::vector<std::uint8_t>* out, std::string* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn, png_warn_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, write_mem, flush_mem);
  png_set_compression_level(png, level);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height), 8,
               PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  if (!b->texts.empty()) png_set_text(png, info, b->texts.data(), static_cast<int>(b->texts.size()));
  png_set_rows(png, info, b->rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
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
  if (def.compression_level < 0 || def.compression_level > 9)
    throw std::invalid_argument("encode_png: compression level " + std::to_string(def.compression_level) + " not in 0..9");
  std::vector<std::uint8_t> out;
  out.reserve(img.pixels.size() / 4 + 1024);
  EncodeBuffers b;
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
  if (!encode_raw(img, &b, def.compression_level, def.all_filters ? PNG_ALL_FILTERS : PNG_FILTER_PAETH, &out, &err)) throw std::runtime_error("encode_png: " + err);
  return out;
}

void write_png(const std::string& path, const Image& img, const PngMetadata& meta, const PngDef& def) {
  const std::vector<std::uint8_t> bytes = encode_png(img, meta, def);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("write_png: cannot create '" + tmp + "': " + std::strerror(errno));
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int e1 = errno;
  const bool flushed = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int e2 = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !flushed || !closed) {
    std::remove(tmp.c_str());
    throw std::runtime_error("write_png: writing '" + tmp + "' failed: " + std::strerror(!wrote ? e1 : e2));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("write_png: rename '" + tmp + "' -> '" + path + "' failed: " + std::strerror(e));
  }
}

Image read_png(const std::string& path) { return read_file(path).img; }
PngMetadata read_png_text(const std::string& path) { return read_file(path).text; }

}  // namespace flockbox::render
