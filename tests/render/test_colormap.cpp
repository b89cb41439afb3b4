// Colour maps: viridis endpoints and monotone lightness, greys, NaN transparent, clamping, and a
// categorical palette whose first colours are distinct and deterministic.
#include "render/colormap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

using namespace flockbox::render;

namespace {
int luma(const Color& c) { return 299 * c.r + 587 * c.g + 114 * c.b; }
}  // namespace

TEST(Colormap, ViridisRunsFromDarkPurpleToYellow) {
  const auto& t = viridis_table();
  EXPECT_LT(t[0].g, 20);            // matplotlib: #440154
  EXPECT_GT(t[0].b, 70);
  EXPECT_GT(t[255].r, 230);         // #fde725
  EXPECT_GT(t[255].g, 220);
  EXPECT_LT(t[255].b, 60);
  for (int i = 8; i < 256; i += 8) EXPECT_GT(luma(t[i]), luma(t[i - 8])) << i;  // perceptually ordered
  EXPECT_EQ(colormap(ColormapKind::Viridis, 0.0).r, t[0].r);
  EXPECT_EQ(colormap(ColormapKind::Viridis, 1.0).g, t[255].g);
}

TEST(Colormap, ClampsAndMapsNaNToTransparent) {
  const Color lo = colormap(ColormapKind::Viridis, -3.0), hi = colormap(ColormapKind::Viridis, 7.0);
  const Color z = colormap(ColormapKind::Viridis, 0.0), o = colormap(ColormapKind::Viridis, 1.0);
  EXPECT_EQ(lo.r, z.r);
  EXPECT_EQ(hi.b, o.b);
  EXPECT_EQ(colormap(ColormapKind::Viridis, std::numeric_limits<double>::quiet_NaN()).a, 0);
  const Color g0 = colormap(ColormapKind::Greys, 0.0), g1 = colormap(ColormapKind::Greys, 1.0);
  EXPECT_EQ(g0.r, g0.g);
  EXPECT_EQ(g1.g, g1.b);
  EXPECT_NE(luma(g0), luma(g1));
}

TEST(Colormap, CategoricalColoursAreDistinctAndStable) {
  std::set<std::uint32_t> seen;
  for (int i = 0; i < 40; ++i) {
    const Color c = categorical(i);
    EXPECT_EQ(c.a, 255);
    seen.insert(static_cast<std::uint32_t>(c.r) << 16 | static_cast<std::uint32_t>(c.g) << 8 | c.b);
    EXPECT_EQ(categorical(i).r, c.r);
  }
  EXPECT_EQ(seen.size(), 40u);
  EXPECT_EQ(categorical(0).r, 31);  // tab10 blue #1f77b4
  EXPECT_EQ(categorical(0).g, 119);
}
