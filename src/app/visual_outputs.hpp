#pragma once
// Frames, final.png, plots and the optional movie of a run, hooked onto RunOptions.
#include <utility>

#include "sim/run.hpp"

namespace flockbox {

struct VisualOptions {
  bool frames = false;
  int frame_every = 0;           ///< steps between frames; 0 = about 200 frames per run
  std::pair<int, int> size{800, 800};
  bool video = false;
  bool plots = true;             ///< final.png and plots/ at the end of the run
};

void attach_visual_outputs(RunOptions& opt, const VisualOptions& vis);

}  // namespace flockbox
