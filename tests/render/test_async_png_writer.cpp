// AsyncPngWriter: the files are those write_png writes, in any number, with a bounded queue; an error
// on the writer's thread comes back to the caller with the path.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "render/async_png_writer.hpp"
#include "test_paths.hpp"

using namespace flockbox::render;
namespace fs = std::filesystem;

namespace {

Image picture(int k) {
  Image img(23 + k, 17, {255, 255, 255, 255});
  for (int x = 0; x < img.width; ++x) img.set(x, (x * k) % 17, {static_cast<std::uint8_t>(10 * k), 40, 200, 255});
  return img;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace

TEST(AsyncPngWriter, WritesWhatWritePngWrites) {
  const fs::path d = fbtest::scratch_dir("async_png");
  const PngMetadata meta = {{"flockbox.step", "3"}};
  {
    AsyncPngWriter w(2);
    for (int k = 0; k < 12; ++k) w.submit((d / ("a" + std::to_string(k) + ".png")).string(), picture(k), meta);
    w.finish();
    for (int k = 0; k < 12; ++k) {
      const fs::path ref = d / ("ref" + std::to_string(k) + ".png");
      write_png(ref.string(), picture(k), meta);
      EXPECT_EQ(slurp(d / ("a" + std::to_string(k) + ".png")), slurp(ref)) << k;
    }
    w.submit((d / "late.png").string(), picture(1), meta);  // usable after finish(); the destructor waits
  }
  EXPECT_EQ(read_png((d / "late.png").string()).pixels, picture(1).pixels);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  fs::remove_all(d);
}

TEST(AsyncPngWriter, AWriteErrorReachesTheCaller) {
  AsyncPngWriter w(1);
  const std::string bad = "/nonexistent_flockbox_dir/frame.png";
  w.submit(bad, picture(2), {});
  try {
    w.finish();
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(w.finish());  // reported once
  EXPECT_THROW(AsyncPngWriter(0), std::invalid_argument);
}
