#pragma once
// Colour maps: viridis (256-entry table from the published polynomial fit), greys, and a
// categorical palette for agents.
#include <array>

#include "render/image.hpp"

namespace flockbox::render {

enum class ColormapKind { Viridis, Greys };

/// The 256-entry viridis table, generated once from a degree-6 polynomial fit of matplotlib's viridis.
const std::array<Color, 256>& viridis_table();
/// t in [0, 1] (clamped; NaN → transparent).
Color colormap(ColormapKind kind, double t);
/// Categorical colour i: tab10 for i < 10, then golden-angle hues (distinct, deterministic).
Color categorical(int i);

}  // namespace flockbox::render
