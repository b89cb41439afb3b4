#pragma once
// Frames, final.png, plots and the optional movie of a run, hooked onto RunOptions.
#include <filesystem>
#include <string>
#include <utility>

#include "sim/run.hpp"

namespace flockbox {

struct VisualOptions {
  bool frames = false;
  int frame_every = 0;           ///< steps between frames; 0 = about 200 frames per run
  std::pair<int, int> size{800, 800};
  bool video = false;
  bool plots = true;             ///< final.png and plots/ at the end of the run (needs the trace)
};

/// Live frames while simulating (observer) and final.png + plots/ + movie at the end.
void attach_visual_outputs(RunOptions& opt, const VisualOptions& vis);

struct RenderFolderOptions {
  bool frames = true;
  int frame_every = 0;           ///< simulation steps between frames, as in `run`; 0 = about 200 frames
  std::pair<int, int> size{800, 800};
  bool plots = true;
};

/// "" or the error naming the first of <run_dir>/frames and <run_dir>/plots that is a symbolic link:
/// render writes only into folders of the run folder itself, never through a link planted there.
std::string symlinked_output_folder(const std::filesystem::path& run_dir);

/// `flockbox render`: frames, final.png and plots from a recorded run folder, no simulation.
/// Throws std::invalid_argument when frames/ or plots/ is a symbolic link (nothing is written).
void render_run_folder(const std::filesystem::path& run_dir, const RenderFolderOptions& options);

/// movie.mp4 from frames/ with ffmpeg if installed; a clear note (not an error) otherwise.
void encode_video(const std::filesystem::path& run_dir);

}  // namespace flockbox
