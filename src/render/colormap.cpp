#include "render/colormap.hpp"

#include <algorithm>
#include <cmath>

namespace flockbox::render {
namespace {

std::uint8_t to_u8(double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

std::array<Color, 256> make_viridis() {
  // Polynomial fit of viridis (c0..c6 per channel, Horner form).
  static constexpr double c[7][3] = {{0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
                                     {0.1050930431085774, 1.404613529898575, 1.384590162594685},
                                     {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
                                     {-4.634230498983486, -5.799100973351585, -19.33244095627987},
                                     {6.228269936347081, 14.17993336680509, 56.69055260068105},
                                     {4.776384997670288, -13.74514537774601, -65.35303263337234},
                                     {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  std::array<Color, 256> t{};
  for (int i = 0; i < 256; ++i) {
    const double x = i / 255.0;
    double ch[3];
    for (int k = 0; k < 3; ++k) {
      double v = c[6][k];
      for (int d = 5; d >= 0; --d) v = v * x + c[d][k];
      ch[k] = v;
    }
    t[static_cast<std::size_t>(i)] = {to_u8(ch[0]), to_u8(ch[1]), to_u8(ch[2]), 255};
  }
  return t;
}

Color hsv(double h, double s, double v) {
  h = std::fmod(h, 1.0) * 6.0;
  const int i = static_cast<int>(h);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), u = v * (1 - s * (1 - f));
  double r = v, g = u, b = p;
  switch (i % 6) {
    case 0: r = v; g = u; b = p; break;
    case 1: r = q; g = v; b = p; break;
    case 2: r = p; g = v; b = u; break;
    case 3: r = p; g = q; b = v; break;
    case 4: r = u; g = p; b = v; break;
    default: r = v; g = p; b = q; break;
  }
  return {to_u8(r), to_u8(g), to_u8(b), 255};
}

}  // namespace

const std::array<Color, 256>& viridis_table() {
  static const std::array<Color, 256> table = make_viridis();
  return table;
}

Color colormap(ColormapKind kind, double t) {
  if (std::isnan(t)) return {0, 0, 0, 0};
  t = std::clamp(t, 0.0, 1.0);
  const auto i = static_cast<std::size_t>(std::lround(t * 255.0));
  if (kind == ColormapKind::Greys) {
    const auto g = static_cast<std::uint8_t>(i);
    return {g, g, g, 255};
  }
  return viridis_table()[i];
}

Color categorical(int i) {
  static constexpr Color tab10[10] = {{31, 119, 180, 255}, {255, 127, 14, 255}, {44, 160, 44, 255},
                                      {214, 39, 40, 255},  {148, 103, 189, 255}, {140, 86, 75, 255},
                                      {227, 119, 194, 255}, {127, 127, 127, 255}, {188, 189, 34, 255},
                                      {23, 190, 207, 255}};
  if (i < 0) i = -i;
  if (i < 10) return tab10[i];
  return hsv(0.07 + 0.6180339887498949 * i, 0.65, 0.85);
}

}  // namespace flockbox::render
