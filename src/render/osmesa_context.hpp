#pragma once
// RAII OSMesa off-screen GL context (software, headless: no DISPLAY needed).
// Tries a 3.3 core profile, falls back to compat. Before the first context it sets
// GALLIUM_DRIVER=llvmpipe unless the caller already set it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/image.hpp"

namespace flockbox::render {

struct GlFns;

class OsMesaContext {
 public:
  static constexpr int kMaxSize = 8192;
  /// Throws std::invalid_argument unless 1 <= width, height <= 8192; std::runtime_error if OSMesa fails.
  OsMesaContext(int width, int height);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void make_current();
  void resize(int width, int height);
  /// glFinish + read back the framebuffer as a top-down RGBA8 image.
  Image read_rgba();
  const GlFns& gl() const { return *gl_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool core_profile() const { return core_; }
  std::string gl_version() const { return version_; }

 private:
  void* ctx_ = nullptr;  // OSMesaContext
  std::vector<std::uint8_t> buffer_;
  std::unique_ptr<GlFns> gl_;
  int width_ = 0, height_ = 0;
  bool core_ = false;
  std::string version_;
};

}  // namespace flockbox::render
