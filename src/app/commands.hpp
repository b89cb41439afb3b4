#pragma once
// The subcommands of `flockbox`. Each returns the process exit code (0 ok, 1 runtime error,
// 2 bad input).
#include <optional>
#include <string>
#include <vector>

namespace flockbox {

struct RunCommand {
  std::string scenario;
  std::string out;
  std::optional<std::string> seed;  ///< text: checked by the one seed rule (scenario/seed.hpp), never wrapped
  std::optional<long> steps;
  std::vector<std::string> overrides;
  bool frames = false;
  int frame_every = 0;   ///< 0 = not given (about 200 frames); needs --frames
  std::string size;      ///< "" = not given (800x800); needs --frames
  bool video = false;    ///< needs --frames
  bool no_trace = false;
  std::string trace_format;  ///< "" (the scenario's trace_format), "csv" or "hdf5"
  int threads = 1;  ///< per-agent stages on this many threads (the trace does not depend on it)
  bool no_plots = false;
  bool quiet = false;
};
struct RenderCommand {
  std::string run_dir;
  int frame_every = 0;
  std::string size = "800x800";
  bool no_frames = false;
};
struct ReproduceCommand {
  std::string out = "renders/paper";
  std::string only;
};
struct SweepCommand {
  std::string spec;
  std::string out;
  int jobs = 1;
  std::string shard;
  bool merge = false;
};

struct ListCommand {
  std::string assets;  ///< "" = ./assets if it exists, else the source tree's assets/
};
struct KeysCommand {
  std::string filter;  ///< keep keys containing this
  bool markdown = false;  ///< the docs' table (docs/scenario-schema.md, between its "keys" markers)
};

int run_command(const RunCommand& cmd);
int list_command(const ListCommand& cmd);
int keys_command(const KeysCommand& cmd);
int render_command(const RenderCommand& cmd);
int reproduce_command(const ReproduceCommand& cmd);
int sweep_command(const SweepCommand& cmd, int argc, char** argv);

/// Parses "WxH" (each 16..8192) or throws std::invalid_argument naming the value.
std::pair<int, int> parse_size(const std::string& s);

}  // namespace flockbox
