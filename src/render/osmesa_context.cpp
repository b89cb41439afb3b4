#include "render/osmesa_context.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "render/gl_functions.hpp"

namespace flockbox::render {
namespace {

void validate_size(int w, int h) {
  if (w < 1 || h < 1 || w > OsMesaContext::kMaxSize || h > OsMesaContext::kMaxSize) {
    throw std::invalid_argument("OsMesaContext: size " + std::to_string(w) + "x" + std::to_string(h) +
                                " outside 1.." + std::to_string(OsMesaContext::kMaxSize) + " per side");
  }
}

}  // namespace

OsMesaContext::OsMesaContext(int width, int height) : gl_(std::make_unique<GlFns>()) {
  validate_size(width, height);
  setenv("GALLIUM_DRIVER", "llvmpipe", 0);  // headless software rasteriser; caller's choice wins
  const int core_attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                              OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext c = OSMesaCreateContextAttribs(core_attribs, nullptr);
  core_ = c != nullptr;
  if (!c) {
    const int compat_attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                  OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0};
    c = OSMesaCreateContextAttribs(compat_attribs, nullptr);
  }
  if (!c) throw std::runtime_error("OsMesaContext: OSMesaCreateContextAttribs failed (core 3.3 and compat)");
  ctx_ = c;
  width_ = width;
  height_ = height;
  buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
  make_current();
#define FLOCKBOX_GL_LOAD(name)                                                               \
  gl_->name = reinterpret_cast<decltype(&::name)>(OSMesaGetProcAddress(#name));            \
  if (!gl_->name) {                                                                          \
    OSMesaDestroyContext(c);                                                                 \
    throw std::runtime_error("OsMesaContext: OSMesaGetProcAddress(\"" #name "\") failed"); \
  }
  FLOCKBOX_GL_FUNCTIONS(FLOCKBOX_GL_LOAD)
#undef FLOCKBOX_GL_LOAD
  const auto* v = reinterpret_cast<const char*>(gl_->glGetString(GL_VERSION));
  version_ = v ? v : "";
}

OsMesaContext::~OsMesaContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void OsMesaContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    throw std::runtime_error("OsMesaContext: OSMesaMakeCurrent failed for " + std::to_string(width_) + "x" +
                             std::to_string(height_));
  }
}

void OsMesaContext::resize(int width, int height) {
  validate_size(width, height);
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
  make_current();
}

Image OsMesaContext::read_rgba() {
  gl_->glFinish();
  Image img;
  img.width = width_;
  img.height = height_;
  img.pixels.resize(buffer_.size());
  gl_->glPixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_->glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, img.pixels.data());
  const std::size_t row = static_cast<std::size_t>(width_) * 4;
  for (int y = 0; y < height_ / 2; ++y) {  // GL rows are bottom-up
    std::swap_ranges(img.pixels.begin() + static_cast<std::ptrdiff_t>(y * row),
                     img.pixels.begin() + static_cast<std::ptrdiff_t>((y + 1) * row),
                     img.pixels.begin() + static_cast<std::ptrdiff_t>((height_ - 1 - y) * row));
  }
  return img;
}

}  // namespace flockbox::render
