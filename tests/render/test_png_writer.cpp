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
