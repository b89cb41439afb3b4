#pragma once
// An undirected communication edge between agents i < j. Edge lists are always sorted
// lexicographically by (i, j) and hold no duplicates.
#include <compare>

namespace flockbox {

struct Edge {
  int i;  ///< smaller agent index
  int j;  ///< larger agent index
  friend constexpr auto operator<=>(const Edge&, const Edge&) = default;
  friend constexpr bool operator==(const Edge&, const Edge&) = default;
};

}  // namespace flockbox
