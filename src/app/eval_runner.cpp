#include "app/eval_runner.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>

#include "app/robustness_figure.hpp"
#include "io/atomic_file.hpp"
#include "safety/safety_filter_registry.hpp"
#include "render/colormap.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<std::string> parse_filters(const std::string& text) {
  std::vector<std::string> out = split_list(text);
  for (const auto& f : out) {
    if (f.empty()) throw ScenarioError("eval: key '--filters' = \"" + text + "\": empty filter name in the list");
    if (std::count(out.begin(), out.end(), f) > 1)
      throw ScenarioError("eval: key '--filters' = \"" + text + "\": filter '" + f + "' is listed twice");
  }
  return out;
}

void print_scorecard(const std::string& name, const std::vector<ScorecardRow>& rows, const fs::path& out) {
  std::cout << "scorecard " << name << " (" << (out / "scorecard.md").string() << ")\n\n" << scorecard_table_md(rows) << "\n";
}

}  // namespace

json eval_scenario(const FamilyDef& family, std::uint64_t seed, const std::string& filter) {
  json doc = family_scenario(family, seed);
  // "<filter>:exact": a certified filter (flockbox) without its robust margins (what it certifies with
  // exact gradients and messages), measured under the same models.
  const auto colon = filter.find(':');
  doc["safety"]["filter"] = filter.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string variant = filter.substr(colon + 1);
    const std::string base = filter.substr(0, colon);
    if (!is_safety_filter(base) || !safety_filter_traits(base).certified || variant != "exact")
      throw ScenarioError("eval: filter '" + filter + "': the only variant is '<certified filter>:exact' (robust margins off), e.g. 'flockbox:exact'");
    doc["safety"]["flockbox"]["robust"] = {{"enabled", false}};
  }
  return doc;
}

SweepSpec eval_plan(const FamilySet& set, const std::vector<std::string>& filters, const std::vector<std::uint64_t>& seeds) {
  json names = json::array();
  for (const auto& f : set.families) names.push_back(f.name);
  const json plan = {{"name", set.name},
                     {"description", set.description},
                     {"source", set.source},
                     {"base", "families:" + set.source},
                     {"steps", 0},
                     {"axes", {{{"key", "family"}, {"name", "family"}, {"values", names}},
                               {{"key", "safety.filter"}, {"name", "filter"}, {"values", filters}}}},
                     {"seeds", seeds}};
  SweepSpec spec = plan_from_json(plan);
  spec.base_label = set.source;
  const std::vector<FamilyDef> families = set.families;
  const std::size_t nf = filters.size();
  spec.scenario_of = [families, filters, nf](const SweepRun& run) {
    const std::size_t c = static_cast<std::size_t>(run.cell);
    return eval_scenario(families.at(c / nf), run.seed, filters.at(c % nf));
  };
  return spec;
}

std::vector<ScorecardRow> write_eval_tables(const SweepSpec& plan, const std::vector<RunRecord>& records, const fs::path& out) {
  const auto rows = scorecard_rows(plan, records);
  write_file_atomic(out / "results.csv", eval_results_csv(plan, records));
  write_file_atomic(out / "scorecard.csv", scorecard_csv(rows));
  std::string md = "# Scorecard: " + plan.name + "\n\n";
  if (!plan.description.empty()) md += plan.description + "\n\n";
  md += "Runs per family x filter: " + std::to_string(plan.seeds.size()) + " seeds, the same generated scenario for "
        "every filter. Columns: docs/mission.md. Violation columns count runs with at least one.\n\n";
  md += scorecard_table_md(rows);
  md += "\nFamily index in plots/: ";
  for (std::size_t k = 0; k < plan.axes.at(0).values.size(); ++k)
    md += (k ? ", " : "") + std::to_string(k + 1) + " = " + format_axis_value(plan.axes[0].values[k]);
  md += "\n";
  write_file_atomic(out / "scorecard.md", md);
  return rows;
}

std::vector<std::string> write_eval_plots(const fs::path& out, const std::vector<ScorecardRow>& rows) {
  std::vector<std::string> families, filters;
  for (const auto& r : rows) {
    if (r.family == "all") continue;
    if (std::find(families.begin(), families.end(), r.family) == families.end()) families.push_back(r.family);
    if (std::find(filters.begin(), filters.end(), r.filter) == filters.end()) filters.push_back(r.filter);
  }
  if (families.empty()) return {};
  auto x_of = [&](const std::string& fam) {
    return static_cast<double>(std::find(families.begin(), families.end(), fam) - families.begin() + 1);
  };
  render::Renderer renderer;
  fs::create_directories(out / "plots");
  std::vector<std::string> written;
  // Families are categories: each filter is a marker per family (no line joins two families), dodged sideways
  // so that filters at the same rate stay visible, with its 95 % Wilson interval as a vertical bar.
  const double dodge = filters.size() > 1 ? 0.5 / static_cast<double>(filters.size()) : 0.0;
  for (int which = 0; which < 3; ++which) {
    render::PlotSpec p;
    p.title = which == 0   ? "Mission success rate (bars: 95 % Wilson interval)"
              : which == 1 ? "Violation rate: runs not collision-free or not connected (bars: 95 % Wilson interval)"
                           : "Median time ratio (time to source / leader alone)";
    p.x_label = "family (index: scorecard.md lists the names; filters side by side)";
    p.y_label = which == 0 ? "success rate" : which == 1 ? "violation rate" : "time ratio";
    if (which < 2) p.y_range = std::make_pair(-0.02, 1.02);
    p.x_range = std::make_pair(0.5, static_cast<double>(families.size()) + 0.5);
    int color = 0;
    for (std::size_t f = 0; f < filters.size(); ++f) {
      const double dx = (static_cast<double>(f) - 0.5 * static_cast<double>(filters.size() - 1)) * dodge;
      render::Series mid;
      mid.label = filters[f];
      mid.color = render::categorical(color++);
      mid.markers = true;
      mid.marker_px = 4.0f;
      for (const auto& r : rows) {
        if (r.family == "all" || r.filter != filters[f] || r.scored() <= 0) continue;
        const double x = x_of(r.family) + dx;
        const long k = which == 0 ? r.success : r.violated;
        const double y = which < 2 ? static_cast<double>(k) / static_cast<double>(r.scored()) : r.median_time_ratio;
        if (!mid.xs.empty()) {  // a gap: no line between two families
          mid.xs.push_back(std::nan(""));
          mid.ys.push_back(std::nan(""));
        }
        mid.xs.push_back(x);
        mid.ys.push_back(y);
        if (which < 2) {
          const WilsonInterval ci = wilson_interval(k, r.scored());
          render::Series bar;  // unlabelled: not in the legend
          bar.color = mid.color;
          bar.width = 1.5f;
          bar.xs = {x, x};
          bar.ys = {ci.lo, ci.hi};
          p.series.push_back(bar);
        }
      }
      p.series.push_back(mid);
    }
    if (which == 2) p.hlines.push_back(render::HLine{1.0, "leader alone", {110, 110, 110, 255}, true});
    const std::string name = which == 0 ? "success_rate.png" : which == 1 ? "violation_rate.png" : "time_ratio.png";
    render::write_png((out / "plots" / name).string(), renderer.render(render::build_plot_scene(p, 1000, 600)),
                      {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION}});
    written.push_back(name);
  }
  return written;
}

// The families' robustness levels, kept beside the plan so that `eval --merge` (which reads no family file)
// draws the same robustness figure.
void write_levels(const fs::path& out, const std::vector<FamilyLevel>& levels) {
  nlohmann::json j = nlohmann::json::array();
  for (const FamilyLevel& l : levels) j.push_back({{"family", l.family}, {"axis", l.axis}, {"value", l.value}});
  write_file_atomic(out / "levels.json", j.dump(2) + "\n");
}

std::vector<FamilyLevel> read_levels(const fs::path& out) {
  std::vector<FamilyLevel> levels;
  std::ifstream in(out / "levels.json");
  if (!in) return levels;  // an eval without robustness levels
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_array()) throw std::runtime_error((out / "levels.json").string() + ": not an array of levels");
  for (const auto& e : j) {
    if (!e.is_object() || !e.contains("family") || !e.contains("axis") || !e.contains("value") ||
        !e["family"].is_string() || !e["axis"].is_string() || !e["value"].is_number())
      throw std::runtime_error((out / "levels.json").string() + ": entry " + e.dump() +
                               " needs a string family and axis and a number value");
    levels.push_back(FamilyLevel{e["family"].get<std::string>(), e["axis"].get<std::string>(), e["value"].get<double>()});
  }
  return levels;
}

int eval_main(const EvalOptions& in) {
  EvalOptions opts = in;
  SweepOptions so;
  so.jobs = opts.jobs;
  so.shard = opts.shard;
  so.merge = opts.merge;
  so.progress = opts.progress;
  so.command = "eval";
  so.timeout = opts.timeout;
  std::vector<ScorecardRow> rows;
  std::vector<FamilyLevel> levels;  // families on a robustness axis (plots/robustness.png)
  std::string name;
  so.write_tables = [&rows](const SweepSpec& plan, const std::vector<RunRecord>& records, const fs::path& out) {
    rows = write_eval_tables(plan, records, out);
  };
  int rank = 0;
  const int code = sweep_session("eval", !opts.merge, [&](int r) {
    rank = r;
    if (opts.merge) {
      so.out = !opts.out.empty() ? opts.out : fs::path(opts.families);
      if (so.out.empty()) throw std::invalid_argument("eval --merge: key 'out' is empty: give the eval output folder");
      const SweepReport rep = merge_sweep(so.out, so);
      name = so.out.filename().string();
      levels = read_levels(so.out);
      if (opts.progress) std::cerr << "eval: merged " << rep.total << " planned runs (" << rep.failed << " failed)\n";
      return;
    }
    if (opts.families.empty()) throw std::invalid_argument("eval: key 'families' is empty: give a family JSON file");
    if (opts.jobs < 1 || opts.jobs > 1024)
      throw std::invalid_argument("eval: key '--jobs' = " + std::to_string(opts.jobs) + ": must be in [1, 1024]");
    if (!opts.shard.empty()) parse_shard(opts.shard);
    const FamilySet set = load_families(opts.families);
    for (const FamilyDef& f : set.families)
      if (!f.level_axis.empty()) levels.push_back(FamilyLevel{f.name, f.level_axis, f.level_value});
    const std::vector<std::string> filters = opts.filters.empty() ? set.filters : parse_filters(opts.filters);
    const std::vector<std::uint64_t> seeds =
        opts.seeds.empty() ? set.seeds : parse_seed_list(opts.seeds, "eval: key '--seeds'");
    // Every filter must be one the loader accepts, on every family (nothing is written before this).
    for (const auto& filt : filters)
      for (const auto& fam : set.families)
        (void)load_scenario(eval_scenario(fam, seeds.front(), filt), "--filters " + filt + ", family " + fam.name);
    const SweepSpec spec = eval_plan(set, filters, seeds);
    name = spec.name;
    so.out = !opts.out.empty() ? opts.out : fs::path("renders") / "eval" / spec.name;
    const SweepReport rep = run_sweep(spec, so);
    if (rank == 0 && !levels.empty()) write_levels(so.out, levels);
    if (rank == 0 && opts.progress)
      std::cerr << "eval " << spec.name << ": " << rep.selected << " runs (" << rep.skipped << " resumed, " << rep.executed
                << " run now, " << rep.failed << " failed) -> " << so.out.string() << "\n";
  });
  if (code != 0 || rank != 0 || !opts.shard.empty() || rows.empty()) return code;
  print_scorecard(name, rows, so.out);
  if (opts.plots) {
    try {
      for (const auto& f : write_eval_plots(so.out, rows)) std::cerr << "wrote " << (so.out / "plots" / f).string() << "\n";
      const std::string fig = write_robustness_figure(so.out, rows, levels);
      if (!fig.empty()) std::cerr << "wrote " << (so.out / "plots" / fig).string() << "\n";
    } catch (const std::exception& e) {
      std::cerr << "flockbox eval: error: plots: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace flockbox
