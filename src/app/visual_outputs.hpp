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
  /// The trace was just written by this process (`run`'s final.png and plots): the first pass only finds
  /// the camera instead of checking every row (a 46 MB trace: 0.6 s).
  bool own_trace = false;
};

/// "" or the error naming the first output a render with these options may not write: a frames/ or plots/
/// that is a symbolic link (render writes only into the run folder itself, never through a planted link),
/// or not a folder (a user's file of that name), an entry of frames/ that a render does not write (the old
/// frames/ is removed whole), a final.png that is a folder.
std::string render_output_problem(const std::filesystem::path& run_dir, const RenderFolderOptions& options);

/// `flockbox render`: frames, final.png and plots from a recorded run folder, no simulation. First recovers
/// the frame set an interrupted render left aside (.frames.old-<pid>, one note line). Then checks, writing
/// nothing on failure: std::invalid_argument for render_output_problem(), std::runtime_error naming the file
/// for a trace that does not read whole (viz::check_recorded_trace). Then moves the old frames/ aside, draws,
/// marks the new frames/ complete (frames/.complete) and removes the old set, or puts it back if drawing fails.
void render_run_folder(const std::filesystem::path& run_dir, const RenderFolderOptions& options);

/// movie.mp4 from frames/ with ffmpeg if installed; a clear note (not an error) otherwise.
void encode_video(const std::filesystem::path& run_dir);

}  // namespace flockbox
