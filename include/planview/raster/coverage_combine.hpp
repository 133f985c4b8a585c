// How coverages that meet in a pixel combine: shared by the boxes' coverage renderer
// and the map layers.
#pragma once

namespace planview {

/// How the coverages of the shapes of one channel combine in a pixel.
enum class CoverageCombine {
  sum,  ///< saturating sum min(1, sum of coverages): exact for shapes that do not overlap
  max,  ///< the largest coverage of any one shape
};

}  // namespace planview
