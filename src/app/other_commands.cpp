#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "flockbox_source_dir.hpp"
#include "app/commands.hpp"
#include "app/scenario_keys.hpp"
#include "app/sweep_plots.hpp"
#include "app/sweep_runner.hpp"
#include "app/visual_outputs.hpp"
#include "sim/interrupt.hpp"
#include "sim/run.hpp"

namespace flockbox {

int render_command(const RenderCommand& cmd) {
  namespace fs = std::filesystem;
  RenderFolderOptions o;
  o.frames = !cmd.no_frames;
  o.frame_every = cmd.frame_every;
  try {
    o.size = parse_size(cmd.size);
    if (cmd.frame_every < 0) throw std::invalid_argument("--every " + std::to_string(cmd.frame_every) + ": must be >= 1");
  } catch (const std::invalid_argument& e) {
    std::cerr << "flockbox render: error: " << e.what() << "\n";
    return 2;
  }
  const fs::path dir = cmd.run_dir;
  if (const std::string note = recover_run_folder(dir); !note.empty()) std::cerr << "note: " << note << "\n";
  if (!is_finished_run_folder(dir)) {
    std::cerr << "flockbox render: error: '" << dir.string()
              << "' is not a finished run folder (no summary.json): `flockbox run` writes one\n";
    return 2;
  }
  {  // A summary that is not one (truncated, replaced) says the folder was disturbed: render nothing from it.
    std::ifstream in(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      std::cerr << "flockbox render: error: '" << (dir / "summary.json").string()
                << "' is not a run summary (not a JSON object); rerun `flockbox run` to rewrite the folder\n";
      return 2;
    }
  }
  try {
    const InterruptGuard guard;  // SIGINT/SIGTERM stop the render between frames, leaving the folder as it was
    render_run_folder(dir, o);
  } catch (const std::invalid_argument& e) {
    std::cerr << "flockbox render: error: " << e.what() << "\n";
    return 2;
  } catch (const Interrupted& e) {
    std::cerr << "flockbox render: " << e.what() << "\n";
    return e.exit_code();
  }
  std::cout << "rendered " << cmd.run_dir << (o.frames ? " (frames/, " : " (") << "final.png, plots/)\n";
  return 0;
}
int sweep_command(const SweepCommand& c, int, char**) {
  SweepOptions o;
  o.spec = c.spec;
  o.jobs = c.jobs;
  o.shard = c.shard;
  o.merge = c.merge;
  if (!c.out.empty()) {
    o.out = c.out;
  } else if (c.merge) {
    o.out = c.spec;
  } else {
    o.out = std::filesystem::path("renders") / "sweeps" / std::filesystem::path(c.spec).stem();
  }
  const int rc = sweep_main(o);
  // Plots once the results are complete: not per shard, and only on MPI rank 0.
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (rc == 0 && c.shard.empty() && (rank == nullptr || std::string(rank) == "0")) {
    for (const auto& f : write_sweep_plots(o.out)) std::cerr << "wrote " << (o.out / "plots" / f).string() << "\n";
  }
  return rc;
}

namespace {

// The first sentence-ish of a description, cut at a word boundary for one terminal line.
std::string one_line(std::string d, std::size_t width = 96) {
  for (auto& c : d)
    if (c == '\n') c = ' ';
  if (d.size() <= width) return d;
  const auto cut = d.rfind(' ', width - 3);
  return d.substr(0, cut == std::string::npos ? width - 3 : cut) + "...";
}

std::string description_of(const std::filesystem::path& file) {
  try {
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.is_object() ? j.value("description", std::string()) : std::string();
  } catch (const std::exception&) {
    return "(unreadable: not valid JSON)";
  }
}

// *.json below `dir`, sorted; paths as given (relative to the working directory when it is).
std::vector<std::filesystem::path> json_files(const std::filesystem::path& dir, bool recursive) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  auto take = [&](const fs::directory_entry& e) {
    if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path());
  };
  if (recursive)
    for (const auto& e : fs::recursive_directory_iterator(dir, ec)) take(e);
  else
    for (const auto& e : fs::directory_iterator(dir, ec)) take(e);
  std::sort(out.begin(), out.end());
  return out;
}

void list_section(std::ostream& o, const std::string& title, const std::vector<std::filesystem::path>& files,
                  const std::function<std::string(const std::filesystem::path&)>& name) {
  o << title << "\n";
  if (files.empty()) o << "  (none)\n";
  std::size_t w = 0;
  for (const auto& f : files) w = std::max(w, name(f).size());
  for (const auto& f : files) {
    std::string n = name(f);
    n.resize(w, ' ');
    o << "  " << n << "  " << one_line(description_of(f)) << "\n";
  }
}

}  // namespace

int list_command(const ListCommand& cmd) {
  namespace fs = std::filesystem;
  fs::path assets = cmd.assets;
  if (assets.empty()) assets = fs::is_directory("assets") ? fs::path("assets") : fs::path(FLOCKBOX_SOURCE_DIR) / "assets";
  if (!fs::is_directory(assets / "scenarios")) {
    std::cerr << "flockbox list: error: --assets '" << assets.string() << "': no scenarios/ folder in it\n";
    return 2;
  }
  std::vector<fs::path> scenarios, figures;
  for (const auto& f : json_files(assets / "scenarios", true))
    (f.parent_path().filename() == "paper" ? figures : scenarios).push_back(f);
  std::ostringstream o;
  const auto path = [](const fs::path& f) { return f.string(); };
  list_section(o, "scenarios (flockbox run FILE):", scenarios, path);
  // Paper figures: assets/scenarios/paper/figN_*.json, run together by `flockbox reproduce`.
  list_section(o, "paper figures (flockbox reproduce [--only figN], or flockbox run FILE):", figures,
               [](const fs::path& f) {
                 const std::string stem = f.stem().string();
                 return stem.substr(0, stem.find('_')) + "  " + f.string();
               });
  list_section(o, "sweeps (flockbox sweep FILE):", json_files(assets / "sweeps", false), path);
  if (fs::is_directory(assets / "families"))
    list_section(o, "scenario families (" + (assets / "families").string() + "):", json_files(assets / "families", true),
                 path);
  o << "scenario keys: flockbox keys [FILTER]\n";
  std::cout << o.str();
  return 0;
}

int keys_command(const KeysCommand& cmd) {
  std::cout << (cmd.markdown ? format_scenario_keys_markdown(scenario_keys(), cmd.filter)
                             : format_scenario_keys(scenario_keys(), cmd.filter));
  return 0;
}

}  // namespace flockbox
