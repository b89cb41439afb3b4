// flockbox.run (the CLI's `flockbox run`), flockbox.read_run, flockbox.render, flockbox.save_png, and the
// CLI itself (flockbox._cli, for the installed `flockbox` command).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/eval_runner.hpp"
#include "io/csv.hpp"
#include "io/hdf5_table.hpp"
#include "python/args.hpp"
#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/py_json.hpp"
#include "python/sim_handle.hpp"
#include "render/png_writer.hpp"
#include "scenario/scenario_error.hpp"
#include "sim/run_summary.hpp"
#include "sim/trace_tables.hpp"
#include "viz/frame_maker.hpp"
#include "viz/recorded_run.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace flockbox::python {
namespace {

nlohmann::json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("read_run: cannot open " + p.string());
  return nlohmann::json::parse(in);
}

// Calls a CLI entry point without the GIL, its std::cerr captured. The commands report bad input as
// one line "flockbox <command>: error: ..." and exit code 2: that line (without the prefix) becomes
// a ScenarioError; other non-zero codes a RuntimeError. Output is shown unless quiet.
void call_cli(const std::string& command, bool quiet, const std::function<int()>& f) {
  std::ostringstream err, out;
  int code = 0;
  {
    py::gil_scoped_release nogil;
    struct Restore {
      std::ostream& s;
      std::streambuf* old;
      ~Restore() { s.rdbuf(old); }
    } restore_err{std::cerr, std::cerr.rdbuf(err.rdbuf())}, restore_out{std::cout, std::cout.rdbuf(out.rdbuf())};
    code = f();
  }
  // Both streams are captured (eval prints its scorecard on std::cout): quiet shows neither.
  const std::string text = err.str();
  if (!quiet && !out.str().empty()) py::print(out.str(), py::arg("end") = "");
  if (!quiet && !text.empty()) py::print(text, py::arg("end") = "", py::arg("file") = py::module_::import("sys").attr("stderr"));
  if (code == 0) return;
  const std::string prefix = "flockbox " + command + ": error: ";
  std::string line = text.substr(0, text.find('\n'));
  if (const auto at = text.find(prefix); at != std::string::npos) {
    line = text.substr(at + prefix.size());
    line = line.substr(0, line.find('\n'));
  }
  if (code == 2) throw ScenarioError(line);
  throw std::runtime_error("flockbox " + command + " failed (exit " + std::to_string(code) + "): " + line);
}

py::dict run(const fs::path& scenario, const fs::path& out, py::object seed,
             std::optional<long> steps, std::optional<py::dict> overrides, bool frames, int every,
             std::optional<std::pair<int, int>> size, bool video, bool trace, bool plots, bool quiet) {
  RunCommand cmd;
  cmd.scenario = scenario.string();
  cmd.out = out.string();
  if (!seed.is_none()) cmd.seed = std::to_string(seed_arg(seed, "run: seed"));
  cmd.steps = steps;
  if (overrides)
    for (auto kv : *overrides)  // --set key=value, the value as JSON
      cmd.overrides.push_back(std::string(py::str(kv.first)) + "=" + to_json(kv.second, py::str(kv.first)).dump());
  cmd.frames = frames;
  cmd.frame_every = every;
  if (size) cmd.size = std::to_string(size->first) + "x" + std::to_string(size->second);
  cmd.video = video;
  cmd.no_trace = !trace;
  cmd.no_plots = !plots;
  cmd.quiet = quiet;
  call_cli("run", quiet, [&] { return run_command(cmd); });
  return from_json(to_json(read_summary_file((out / "summary.json").string())));  // checked: every key, typed
}

// "a,b" from None, a str or a sequence.
std::string comma_list(py::handle o) {
  if (o.is_none()) return "";
  if (py::isinstance<py::str>(o)) return o.cast<std::string>();
  std::string r;
  for (auto x : o) {
    if (!r.empty()) r += ',';
    r += std::string(py::str(x));
  }
  return r;
}

// A CSV table as a list of row dicts; cells that parse as numbers become floats.
py::list csv_records(const fs::path& path) {
  const CsvTable t = read_csv(path.string());
  py::list rows;
  for (const auto& row : t.rows) {
    py::dict d;
    for (size_t c = 0; c < t.header.size() && c < row.size(); ++c) {
      char* end = nullptr;
      const double x = std::strtod(row[c].c_str(), &end);
      if (!row[c].empty() && end && *end == '\0') d[py::str(t.header[c])] = x;
      else d[py::str(t.header[c])] = row[c];
    }
    rows.append(d);
  }
  return rows;
}

// `flockbox eval`.
py::list eval(const fs::path& families, const fs::path& out, py::object filters, py::object seeds, int jobs,
              std::optional<double> timeout, bool plots, bool quiet) {
  EvalOptions o;
  o.families = families.string();
  o.out = out;
  o.filters = comma_list(filters);
  o.seeds = comma_list(seeds);
  o.jobs = jobs;
  o.timeout = timeout ? *timeout : -1.0;
  o.plots = plots;
  o.progress = !quiet;
  call_cli("eval", quiet, [&] { return eval_main(o); });
  return csv_records(out / "scorecard.csv");
}

struct RunData {
  fs::path dir;
  py::object scenario, summary;
  py::dict agents, edges;
  py::ssize_t n = 0, recorded = 0;
};

// Numeric columns of a trace CSV; `per_agent` reshapes each to (S, n). String columns are skipped.
py::dict columns(const CsvTable& t, py::ssize_t n_per_row_group) {
  py::dict d;
  const auto rows = static_cast<py::ssize_t>(t.rows.size());
  for (size_t c = 0; c < t.header.size(); ++c) {
    if (t.header[c] == "role") continue;  // leader/follower: the scenario's leader index says it
    std::vector<py::ssize_t> shape{rows};
    if (n_per_row_group > 0) shape = {rows / n_per_row_group, n_per_row_group};
    d[py::str(t.header[c])] = make_array<double>(shape, [&](double* p) {
      for (py::ssize_t r = 0; r < rows; ++r) p[r] = to_double(t.rows[static_cast<size_t>(r)][c]);
    });
  }
  return d;
}

// Numeric columns of an HDF5 trace table (sim/trace_tables.hpp): the same names, order and values as
// columns() of its CSV (role, a label, is not among them).
py::dict columns(const std::vector<std::pair<std::string, std::vector<double>>>& cols, py::ssize_t n_per_row_group) {
  py::dict d;
  for (const auto& [name, values] : cols) {
    const auto rows = static_cast<py::ssize_t>(values.size());
    std::vector<py::ssize_t> shape{rows};
    if (n_per_row_group > 0) shape = {rows / n_per_row_group, n_per_row_group};
    d[py::str(name)] = make_array<double>(shape, [&](double* p) { std::copy(values.begin(), values.end(), p); });
  }
  return d;
}

RunData read_run(const fs::path& dir) {
  RunData r;
  r.dir = dir;
  const nlohmann::json sc = read_json_file(dir / "scenario.resolved.json");
  r.scenario = from_json(sc);
  r.summary = fs::exists(dir / "summary.json") ? from_json(to_json(read_summary_file((dir / "summary.json").string()))) : py::none();
  r.n = sc.at("agents").at("count").get<py::ssize_t>();
  const auto check_rows = [&](size_t rows, const std::string& source) {
    if (r.n <= 0 || rows % static_cast<size_t>(r.n) != 0)
      throw std::runtime_error("read_run: " + source + " has " + std::to_string(rows) +
                               " rows, not a multiple of agents.count = " + std::to_string(r.n));
    r.recorded = static_cast<py::ssize_t>(rows) / r.n;
  };
  if (is_hdf5_trace(dir)) {  // trace/trace.h5 (trace_format = "hdf5")
    std::vector<std::pair<std::string, std::vector<double>>> agents, edges;
    {
      py::gil_scoped_release nogil;
      agents = read_hdf5_numeric_columns(trace_h5_path(dir), "agents");
      edges = read_hdf5_numeric_columns(trace_h5_path(dir), "edges");
    }
    check_rows(agents.empty() ? 0 : agents.front().second.size(), trace_h5_path(dir).string() + ":/agents");
    r.agents = columns(agents, r.n);
    r.edges = columns(edges, 0);
    return r;
  }
  CsvTable agents, edges;
  {
    py::gil_scoped_release nogil;
    agents = read_csv(trace_csv_path(dir, TraceTable::kAgents).string());
    edges = read_csv(trace_csv_path(dir, TraceTable::kEdges).string());
  }
  check_rows(agents.rows.size(), agents.source);
  r.agents = columns(agents, r.n);
  r.edges = columns(edges, 0);
  return r;
}

py::array_t<std::uint8_t> to_array(const render::Image& img) {
  return make_array<std::uint8_t>({img.height, img.width, 3}, [&](std::uint8_t* p) {
    const size_t count = static_cast<size_t>(img.width) * static_cast<size_t>(img.height);
    for (size_t k = 0; k < count; ++k)
      for (int c = 0; c < 3; ++c) p[3 * k + static_cast<size_t>(c)] = img.pixels[4 * k + static_cast<size_t>(c)];
  });
}

// (W, H) in [16, 8192] from a pair of ints, else one line naming the argument.
std::pair<int, int> frame_size(py::handle size) {
  const std::string rule = ": need (width, height), two ints in [16, 8192] px";
  if (!py::isinstance<py::sequence>(size) || py::isinstance<py::str>(size) || py::len(size) != 2)
    throw py::type_error("render: size " + value_text(size) + rule);
  const auto seq = py::reinterpret_borrow<py::sequence>(size);
  const long w = count_arg(seq[0], "render: size[0]", 0), h = count_arg(seq[1], "render: size[1]", 0);
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    throw py::value_error("render: size (" + std::to_string(w) + ", " + std::to_string(h) + ")" + rule);
  return {static_cast<int>(w), static_cast<int>(h)};
}

// A recorded step of a run folder drawn as `flockbox render` draws its frames: the camera fitted to the
// whole trace, trails up to that step. step: a recorded step number, or -1 for the last one.
render::Image render_recorded(const fs::path& dir, long step, int width, int height, const std::string& title) {
  // The GIL stays held: the cached renderer (one OSMesa context per size) is shared by every caller.
  const viz::RecordedExtent extent = viz::check_recorded_trace(dir);
  if (extent.last_step < 0) throw std::runtime_error("render: " + dir.string() + " has no recorded step");
  viz::RecordedStepReader reader(dir);
  viz::FrameOptions fo;
  viz::read_render_options(reader.scenario(), fo);
  viz::FrameMaker maker(reader.scenario(), fo);
  maker.fit_camera(extent.box);
  const long want = step < 0 ? extent.last_step : step;
  viz::RecordedStep cur;
  while (reader.next(cur)) {
    maker.push(cur);
    if (cur.step == want) return maker.image(cur, cached_renderer(width, height), title, width, height);
    if (cur.step > want) break;
  }
  throw py::value_error("render: step = " + std::to_string(want) + " is not a recorded step of " + dir.string() +
                        " (steps 0.." + std::to_string(extent.last_step) + ", every scenario.record_every)");
}

py::array_t<std::uint8_t> render_any(py::handle source, const py::args& extra, py::handle size_obj, const std::string& title,
                                     py::handle step_obj, const py::kwargs& unknown) {
  no_extra_args("render", extra, unknown, {"source", "size", "title", "step"}, 1);
  const auto [w, h] = frame_size(size_obj);
  const long step = step_obj.is_none() ? -1 : count_arg(step_obj, "render: step", 0);
  if (SimHandle* sim = sim_handle_or_null(source)) {
    if (step >= 0) throw py::value_error("render: step is for a run folder; a Simulation draws its last step taken");
    return to_array(sim->render(w, h, title));  // the GIL stays held: one OSMesa context per size is shared
  }
  if (py::isinstance<RunData>(source)) return to_array(render_recorded(source.cast<const RunData&>().dir, step, w, h, title));
  if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__"))
    return to_array(render_recorded(fs::path(std::string(py::str(py::module_::import("os").attr("fspath")(source)))),
                                    step, w, h, title));
  throw py::type_error("render: source " + value_text(source) +
                       ": need a Simulation, a RunData (read_run) or a run folder path");
}

void save_png(py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> a, const fs::path& path) {
  if (a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4))
    throw py::value_error("save_png: image must be (H, W, 3) or (H, W, 4) uint8");
  const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1)), ch = static_cast<int>(a.shape(2));
  render::Image img(w, h);
  for (size_t k = 0; k < static_cast<size_t>(w) * static_cast<size_t>(h); ++k)
    for (int c = 0; c < 4; ++c)
      img.pixels[4 * k + static_cast<size_t>(c)] = c < ch ? a.data()[static_cast<size_t>(ch) * k + static_cast<size_t>(c)] : 255;
  render::write_png(path.string(), img);
}

}  // namespace

void bind_run(py::module_& m) {
  m.def("run", &run, py::arg("scenario"), py::kw_only(), py::arg("out"), py::arg("seed") = py::none(),
        py::arg("steps") = py::none(), py::arg("overrides") = py::none(), py::arg("frames") = false,
        py::arg("every") = 0, py::arg("size") = py::none(), py::arg("video") = false,
        py::arg("trace") = true, py::arg("plots") = true, py::arg("quiet") = true, R"doc(
``flockbox run`` from Python (the same C++ entry point): simulate the scenario file and write the run
folder `out` (scenario.resolved.json, trace/, frames/, final.png, plots/, summary.json).

seed, steps, overrides ({"dotted.key": value}) as --seed, --steps, --set; frames, every, size (W, H)
(default 800 x 800), video as --frames, --every, --size, --video (these three need frames=True); trace=False / plots=False as --no-trace / --no-plots;
quiet=False prints progress and the summary. Returns summary.json as a dict. A bad scenario raises
ScenarioError before anything is written.)doc");

  m.def("eval", &eval, py::arg("families"), py::kw_only(), py::arg("out"), py::arg("filters") = py::none(),
        py::arg("seeds") = py::none(), py::arg("jobs") = 1, py::arg("timeout") = py::none(), py::arg("plots") = true,
        py::arg("quiet") = true, R"doc(
``flockbox eval`` from Python (the same C++ entry point): score the mission on every family x seed x
filter of a family file (assets/families/, docs/mission.md) and write the output folder `out`
(results.csv, scorecard.csv, scorecard.md, plots/, runs/; resumable).

filters: e.g. ["paper", "flockbox"] or "paper,flockbox" (default: the file's); seeds: e.g. [1, 4, 9]
or "1-50" (default: the file's); jobs: parallel runs (forked); timeout: s per run. Returns the rows of
scorecard.csv as dicts (numbers as floats). Bad input raises ScenarioError with the CLI's line.)doc");

  py::class_<RunData>(m, "RunData", R"doc(
A run folder read back (read_run). S recorded steps, n agents, R edge rows.

The trace is read from trace/agents.csv and trace/edges.csv, or from trace/trace.h5 (trace_format =
"hdf5"): the same arrays, bit for bit, from either.

agents: {column: (S, n) float64} for every numeric column of trace/agents.csv (docs/outputs.md),
  e.g. agents["x"], agents["v"], agents["a_cmd"], agents["step"], agents["t"].
edges: {column: (R,) float64} for every column of trace/edges.csv (one row per directed edge and
  recorded step: step, t, i, j, mu_ij, d_ij, h_ij, gamma_ij, ...).
scenario: scenario.resolved.json as a dict; summary: summary.json as a dict (None for an unfinished run).)doc")
      .def_readonly("dir", &RunData::dir)
      .def_readonly("scenario", &RunData::scenario)
      .def_readonly("summary", &RunData::summary)
      .def_readonly("agents", &RunData::agents)
      .def_readonly("edges", &RunData::edges)
      .def_readonly("n", &RunData::n)
      .def_readonly("recorded_steps", &RunData::recorded, "S, the number of recorded steps")
      .def_property_readonly("t", [](const RunData& r) { return r.agents["t"].attr("__getitem__")(py::make_tuple(py::slice(0, r.recorded, 1), 0)); },
                             "(S,) s: time of each recorded step")
      .def_property_readonly("positions", [](const RunData& r) {
        return py::module_::import("numpy").attr("stack")(py::make_tuple(r.agents["x"], r.agents["y"]), py::arg("axis") = -1); },
        "(S, n, 2) m")
      .def("__repr__", [](const RunData& r) {
        return "<flockbox.RunData '" + r.dir.string() + "' S=" + std::to_string(r.recorded) + " n=" + std::to_string(r.n) + ">"; });
  m.def("read_run", &read_run, py::arg("dir"), "Read a run folder (flockbox run, flockbox.run or a Simulation's trace_dir) "
        "into NumPy arrays: a RunData.");

  m.def("render", &render_any, py::arg("source"), py::kw_only(), py::arg("size") = py::make_tuple(800, 800),
        py::arg("title") = "", py::arg("step") = py::none(), R"doc(
The frame ``flockbox run --frames`` draws (OSMesa): agents at their true radius, trails, edges
(CBF-active ones highlighted), headings, gradient-difference arrows, obstacles, the source and the
field's heat map. size = (W, H) px. Returns (H, W, 3) uint8.

source: a Simulation: its last step taken, trails from the first step (before the first step: the
  initial state, t = 0, without edges); a RunData (read_run) or a run folder path: a recorded step as
  ``flockbox render DIR`` draws it (camera fitted to the whole trace), the last one or `step` (a
  recorded step number, every scenario.record_every).)doc");
  m.def("_cli", [](const std::vector<std::string>& argv) {
          std::vector<std::string> args = argv;
          std::vector<char*> ptrs;
          for (auto& a : args) ptrs.push_back(a.data());
          ptrs.push_back(nullptr);
          py::gil_scoped_release nogil;
          return run_cli(static_cast<int>(args.size()), ptrs.data());
        },
        py::arg("argv"), "The `flockbox` command (argv[0] is the program name) in this process; returns its exit code. "
        "flockbox.__main__ and the installed `flockbox` script call it.");
  m.def("read_png", [](const fs::path& path) {
          const render::Image img = render::read_png(path.string());
          return make_array<std::uint8_t>({img.height, img.width, 4}, [&](std::uint8_t* p) {
            std::copy(img.pixels.begin(), img.pixels.end(), p);
          });
        },
        py::arg("path"), "Read a PNG (8 or 16 bit) as an (H, W, 4) uint8 RGBA array.");
  m.def("save_png", &save_png, py::arg("image"), py::arg("path"),
        "Write an (H, W, 3) or (H, W, 4) uint8 image as PNG (atomically: temporary file, then rename).");
}

}  // namespace flockbox::python
