// PNG round trip, metadata, atomic write and determinism.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <unistd.h>

#include "render/png_writer.hpp"

using namespace flockbox::render;
namespace fs = std::filesystem;

namespace {

Image pattern(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.set(x, y, {static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 13), static_cast<std::uint8_t>(x ^ y),
                     static_cast<std::uint8_t>(255 - x)});
  return img;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("flockbox_png_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

const PngMetadata kMeta = {{"scenario", "ring_12"}, {"seed", "42"}, {"step", "1500"}, {"t", "75.0"},
                           {"flockbox version", FLOCKBOX_VERSION}};

}  // namespace

TEST(PngWriter, RoundTripPixelsAndMetadata) {
  const fs::path d = temp_dir("rt");
  const Image img = pattern(33, 17);
  write_png((d / "a.png").string(), img, kMeta);
  const Image back = read_png((d / "a.png").string());
  ASSERT_EQ(back.width, 33);
  ASSERT_EQ(back.height, 17);
  EXPECT_EQ(back.pixels, img.pixels);
  EXPECT_EQ(read_png_text((d / "a.png").string()), kMeta);
  fs::remove_all(d);
}

TEST(PngWriter, NoTmpLeftAndByteIdentical) {
  const fs::path d = temp_dir("det");
  const Image img = pattern(64, 40);
  write_png((d / "a.png").string(), img, kMeta);
  write_png((d / "b.png").string(), img, kMeta);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 2);
  EXPECT_EQ(slurp(d / "a.png"), slurp(d / "b.png"));
  EXPECT_EQ(encode_png(img, kMeta), encode_png(img, kMeta));
  fs::remove_all(d);
}

TEST(PngWriter, OverwriteReplacesAtomically) {
  const fs::path d = temp_dir("ow");
  write_png((d / "a.png").string(), pattern(8, 8));
  const Image b = pattern(5, 3);
  write_png((d / "a.png").string(), b);
  EXPECT_EQ(read_png((d / "a.png").string()).pixels, b.pixels);
  fs::remove_all(d);
}

TEST(PngWriter, UnwritableDirectoryThrowsWithPath) {
  const std::string path = "/nonexistent_flockbox_dir/sub/frame.png";
  try {
    write_png(path, pattern(4, 4));
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(PngWriter, InvalidInputsThrow) {
  Image bad;
  bad.width = 4;
  bad.height = 4;
  EXPECT_THROW(encode_png(bad), std::invalid_argument);
  EXPECT_THROW(encode_png(pattern(2, 2), {{"", "x"}}), std::invalid_argument);
  EXPECT_THROW(read_png("/nonexistent_flockbox.png"), std::runtime_error);
  const fs::path d = temp_dir("junk");
  std::ofstream(d / "junk.png") << "not a png";
  EXPECT_THROW(read_png((d / "junk.png").string()), std::runtime_error);
  fs::remove_all(d);
}

namespace {

// A frame-like picture: flat areas, a smooth ramp and noise, all opaque (or with varying alpha).
Image frame_like(int w, int h, bool opaque, unsigned seed) {
  Image img(w, h, {255, 255, 255, 255});
  unsigned s = seed;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      s = s * 1664525u + 1013904223u;
      const bool noise = (x / 7 + y / 5) % 3 == 0;
      const auto a = static_cast<std::uint8_t>(opaque ? 255 : (s >> 24));
      if (noise) img.set(x, y, {static_cast<std::uint8_t>(s >> 8), static_cast<std::uint8_t>(s >> 16), static_cast<std::uint8_t>(x + y), a});
      else if (y > h / 2) img.set(x, y, {static_cast<std::uint8_t>(x * 255 / w), 90, static_cast<std::uint8_t>(y), a});
    }
  return img;
}

Image decode(const std::vector<std::uint8_t>& bytes, const fs::path& d, const std::string& name) {
  const fs::path p = d / name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return read_png(p.string());
}

}  // namespace

// Every encoder, level, filter and channel choice is lossless: libpng decodes the same RGBA pixels and
// the same metadata, and the libdeflate bytes are deterministic.
TEST(PngWriter, EveryEncoderSettingDecodesToTheSamePixels) {
  const fs::path d = temp_dir("enc");
  int k = 0;
  for (const bool opaque : {true, false})
    for (const auto& [w, h] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{130, 64}}) {
      const Image img = frame_like(w, h, opaque, static_cast<unsigned>(w * 31 + h));
      for (const PngEncoder enc : {PngEncoder::kLibdeflate, PngEncoder::kLibpng})
        for (const PngFilter f : {PngFilter::kNone, PngFilter::kSub, PngFilter::kUp, PngFilter::kPaeth, PngFilter::kAdaptive})
          for (const int level : {0, 1, 6})
            for (const bool drop : {true, false}) {
              if (enc == PngEncoder::kLibdeflate && f == PngFilter::kAdaptive) continue;
              PngDef def;
              def.encoder = enc;
              def.filter = f;
              def.compression_level = level;
              def.drop_opaque_alpha = drop;
              const auto bytes = encode_png(img, kMeta, def);
              std::string name = std::to_string(k++);
              name += ".png";
              ASSERT_EQ(decode(bytes, d, name).pixels, img.pixels) << name << " " << w << "x" << h << " opaque " << opaque;
              EXPECT_EQ(read_png_text((d / name).string()), kMeta) << name;
              EXPECT_EQ(bytes, encode_png(img, kMeta, def)) << name;
              // IHDR colour type (byte 25): RGB only when asked and every alpha is 255.
              EXPECT_EQ(bytes[25], opaque && drop ? 2 : 6) << name;
            }
    }
  fs::remove_all(d);
}

TEST(PngWriter, EncoderSettingsAreValidated) {
  PngDef def;
  def.compression_level = 13;  // libdeflate: 0..12
  EXPECT_THROW(encode_png(pattern(2, 2), {}, def), std::invalid_argument);
  def.compression_level = 1;
  def.filter = PngFilter::kAdaptive;  // libpng's choice only
  EXPECT_THROW(encode_png(pattern(2, 2), {}, def), std::invalid_argument);
  def.encoder = PngEncoder::kLibpng;
  EXPECT_NO_THROW(encode_png(pattern(2, 2), {}, def));
  def.compression_level = 10;  // zlib: 0..9
  EXPECT_THROW(encode_png(pattern(2, 2), {}, def), std::invalid_argument);
}

// A link planted at the old temporary name "<path>.tmp" (render, reproduce) or at the PNG's own name
// is not written through: the victim keeps its bytes (issue 24).
TEST(PngWriter, PlantedSymlinksAreNotWrittenThrough) {
  const fs::path d = temp_dir("links");
  { std::ofstream(d / "victim") << "precious"; }
  fs::create_symlink(d / "victim", d / "final.png.tmp");
  fs::create_symlink(d / "victim", d / "fig3.png");
  write_png((d / "final.png").string(), pattern(8, 8));
  write_png((d / "fig3.png").string(), pattern(8, 8));
  EXPECT_EQ(slurp(d / "victim"), "precious");
  EXPECT_FALSE(fs::is_symlink(d / "fig3.png"));
  EXPECT_EQ(read_png((d / "final.png").string()).width, 8);
  fs::remove_all(d);
}
