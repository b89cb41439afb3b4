#include "app/sweep_spec.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "scenario/json_input.hpp"
#include "scenario/json_reader.hpp"
#include "scenario/seed.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// Every part but the last must exist as an object; the last may be new. Returns the rule broken or "".
std::string check_path(const json& doc, const std::string& key) {
  const auto parts = split_key(key);
  const json* cur = &doc;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].empty()) return "empty key part in a dotted key";
    if (!cur->is_object()) return "'" + walked + "' is not an object in the base scenario";
    if (i + 1 == parts.size()) return "";
    walked += (walked.empty() ? "" : ".") + parts[i];
    const auto it = cur->find(parts[i]);
    if (it == cur->end() || it->is_null())
      return "'" + walked + "' does not exist in the base scenario (new keys may only be added to existing objects)";
    cur = &*it;
  }
  return "";
}

void set_path(json& doc, const std::string& key, const json& value) {
  json* cur = &doc;
  const auto parts = split_key(key);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) cur = &(*cur)[parts[i]];
  (*cur)[parts.back()] = value;
}

std::string sanitize(const std::string& id) {
  std::string out;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                    c == '=' || c == ',' || c == '+' || c == '-';
    out += ok ? c : '_';
  }
  if (out.size() > 180) out.resize(180);
  if (out.empty() || out == "." || out == "..") out = "cell";
  return out;
}

// Counted before anything is expanded: 10 axes x 10 values is 1e10 cells, refused at once.
std::size_t count_cells(const SweepSpec& s) {
  std::size_t total = 1;
  for (const auto& a : s.axes) {
    if (a.values.empty()) return 0;
    if (total > kMaxSweepCells / a.values.size()) {
      total = kMaxSweepCells + 1;
      break;
    }
    total *= a.values.size();
  }
  const std::string src = s.source.empty() ? "<sweep>" : s.source;
  if (total > kMaxSweepCells)
    throw std::invalid_argument("sweep " + src + ": key 'axes' = " + std::to_string(s.axes.size()) +
                                " axes: more than " + std::to_string(kMaxSweepCells) +
                                " cells (the product of the axis lengths; stated limit)");
  if (total * std::max<std::size_t>(1, s.seeds.size()) > kMaxSweepRuns)
    throw std::invalid_argument("sweep " + src + ": key 'seeds' = " + std::to_string(s.seeds.size()) + " seeds x " +
                                std::to_string(total) + " cells: more than " + std::to_string(kMaxSweepRuns) +
                                " runs (stated limit)");
  return total;
}

void expand(SweepSpec& s) {
  s.cells.clear();
  s.runs.clear();
  const std::size_t total = count_cells(s);
  std::set<std::string> folders;
  for (std::size_t c = 0; c < total; ++c) {
    SweepCell cell;
    cell.index = static_cast<int>(c);
    std::size_t rest = c;
    cell.values.resize(s.axes.size());
    for (std::size_t k = s.axes.size(); k-- > 0;) {  // last axis fastest
      cell.values[k] = s.axes[k].values[rest % s.axes[k].values.size()];
      rest /= s.axes[k].values.size();
    }
    for (std::size_t k = 0; k < s.axes.size(); ++k)
      cell.id += (k ? "," : "") + s.axes[k].name + "=" + format_axis_value(cell.values[k]);
    if (s.axes.empty()) cell.id = "base";
    cell.folder = sanitize(cell.id);
    if (!folders.insert(cell.folder).second) {
      cell.folder += "~" + std::to_string(c);
      folders.insert(cell.folder);
    }
    s.cells.push_back(std::move(cell));
  }
  for (const SweepCell& cell : s.cells)
    for (std::size_t k = 0; k < s.seeds.size(); ++k) {
      SweepRun r;
      r.index = static_cast<long>(cell.index) * static_cast<long>(s.seeds.size()) + static_cast<long>(k);
      r.cell = cell.index;
      r.seed_index = static_cast<int>(k);
      r.seed = s.seeds[k];
      r.folder = "runs/" + cell.folder + "/" + std::to_string(r.seed);
      s.runs.push_back(r);
    }
}

void name_axes(std::vector<SweepAxis>& axes) {
  std::map<std::string, int> count;
  for (auto& a : axes)
    if (a.name.empty()) count[split_key(a.key).back()]++;
  for (auto& a : axes)
    if (a.name.empty()) a.name = count[split_key(a.key).back()] > 1 ? a.key : split_key(a.key).back();
}

}  // namespace

std::string format_axis_value(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

namespace {

// The base scenario: a path (relative to the working directory, then to the spec's folder) or an inline object.
void read_base(JsonReader& r, const std::filesystem::path& spec_path, SweepSpec& s) {
  const json* b = r.raw("base");
  if (!b) r.fail_rule("key 'base' is required: give a scenario path or an inline scenario object");
  if (b->is_string()) {
    std::filesystem::path p = b->get<std::string>();
    if (p.is_relative() && !std::filesystem::exists(p) && spec_path.has_parent_path()) p = spec_path.parent_path() / p;
    s.base_label = p.string();
    try {
      s.base = read_scenario_json(p.string());
    } catch (const std::exception& e) {
      r.fail("base", *b, std::string("cannot read the base scenario: ") + e.what());
    }
  } else if (b->is_object()) {
    s.base = *b;
    s.base_label = s.source + ":base";
  } else {
    r.fail("base", *b, "must be a scenario path or an inline scenario object");
  }
  if (!s.base.is_object()) r.fail("base", s.base, "the base scenario must be a JSON object");
}

// What makes two axis values one cell: numbers by value (1, 1.0 and 1e0 are one), anything else by its text.
std::string distinct_value_key(const json& v) {
  if (!v.is_number()) return v.dump();
  char buf[40];
  std::snprintf(buf, sizeof buf, "#%.17g", v.get<double>());
  return buf;
}

// Axes: {"dotted.key": [values]} in file order, or [{"key", "values", "name"}].
void read_axes(JsonReader& r, const ordered_json& doc, SweepSpec& s) {
  auto add_axis = [&](const std::string& key, const json& values, const std::string& name) {
    const std::string where = "axes." + key;
    if (!values.is_array()) r.fail(where, values, "must be an array of values");
    if (values.empty()) r.fail(where, values, "an axis needs at least one value");
    const std::string rule = check_path(s.base, key);
    if (!rule.empty()) r.fail(where, values, rule);
    SweepAxis axis;
    axis.key = key;
    axis.name = name;
    std::set<std::string> seen;
    for (const auto& v : values) {
      if (!seen.insert(distinct_value_key(v)).second) r.fail(where, values, "values must be distinct (1 and 1.0 are one value)");
      axis.values.push_back(v);
    }
    for (const auto& other : s.axes)
      if (other.key == key) r.fail(where, values, "the same key appears on two axes");
    s.axes.push_back(std::move(axis));
  };
  const json* a = r.raw("axes");
  if (!a) return;
  if (a->is_object()) {
    const ordered_json& in_order = doc["axes"];  // the file's order is the axes' order
    for (auto it = in_order.begin(); it != in_order.end(); ++it) add_axis(it.key(), json(it.value()), "");
  } else if (a->is_array()) {
    auto entries = r.objects("axes", "");  // an array here: never nullopt, never this rule
    for (JsonReader& e : *entries) {
      const json* key = e.raw("key");
      if (!key || !key->is_string()) e.fail("key", key ? *key : json(), "is required: a dotted scenario key (a string)");
      const json* values = e.raw("values");
      if (!values) e.fail_rule("key '" + e.key_path("values") + "' is required: the axis values (an array)");
      const std::string name = e.string("name", "");
      if (e.has("name") && name.empty()) e.fail("name", name, "must be a non-empty string");
      e.finish();
      add_axis(key->get<std::string>(), *values, name);
    }
  } else {
    r.fail("axes", *a, "must be an object {\"dotted.key\": [values]} or an array of axes");
  }
}

SweepSpec read_sweep_spec(const ordered_json& doc, const std::string& source) {
  const json plain(doc);
  // Messages "sweep <file>: key 'k' = v: rule"; a null is refused like any value of the wrong type.
  JsonReader r(plain, "", "sweep " + source, kStrictDialect);
  SweepSpec s;
  s.source = source;
  const std::filesystem::path spec_path(source);
  s.name = r.string("name", spec_path.stem().string());
  if (!is_safe_name(s.name)) r.fail("name", s.name, kNameRule);
  s.description = r.string("description", "");
  read_base(r, spec_path, s);

  if (r.raw("overrides")) {
    const ordered_json& o = doc["overrides"];  // applied in the file's order
    if (!o.is_object()) r.fail("overrides", json(o), "must be an object {\"dotted.key\": value}");
    for (auto it = o.begin(); it != o.end(); ++it) {
      const std::string rule = check_path(s.base, it.key());
      if (!rule.empty()) r.fail("overrides." + it.key(), json(it.value()), rule);
      set_path(s.base, it.key(), json(it.value()));
    }
  }
  for (const char* k : {"steps", "horizon"}) {
    if (!r.raw(k)) continue;
    const long steps = r.integer(k, 0, 1, 100000000);
    if (s.steps > 0) r.fail(k, steps, "give either 'steps' or 'horizon', not both");
    s.steps = steps;
  }
  if (const json* t = r.raw("timeout")) {
    if (!t->is_number() || !(t->get<double>() >= 0.0)) r.fail("timeout", *t, "must be a number >= 0 (s per run, 0 = none)");
    s.timeout = t->get<double>();
  }
  s.keep_traces = r.boolean("keep_traces", false);

  read_axes(r, doc, s);
  name_axes(s.axes);
  std::set<std::string> names;
  for (const auto& a : s.axes)
    if (!names.insert(a.name).second) r.fail("axes." + a.key, a.name, "two axes have the same name");

  if (auto seeds = r.seed_list("seeds", 1000000)) {
    s.seeds = std::move(*seeds);
  } else {
    const json& bs = s.base.contains("seed") ? s.base["seed"] : json(1);
    const auto seed = seed_from_json(bs);
    if (!seed) r.fail("base.seed", bs, kSeedRule);
    s.seeds = {*seed};
  }
  r.finish();

  (void)count_cells(s);  // refuse an impossible plan before validating or expanding anything
  // The base must be a valid scenario before anything runs.
  json check = s.base;
  if (s.steps > 0) check["steps"] = s.steps;
  check["seed"] = s.seeds.front();
  try {
    validate_scenario(check, s.base_label);
  } catch (const std::exception& e) {
    r.fail("base", s.base_label, std::string("invalid base scenario: ") + e.what());
  }
  expand(s);
  return s;
}

}  // namespace

SweepSpec parse_sweep_spec(const ordered_json& doc, const std::string& source) {
  return rethrow_as_invalid_argument([&] { return read_sweep_spec(doc, source); });
}

SweepSpec load_sweep_spec(const std::string& path) {
  ordered_json doc;
  try {
    doc = parse_ordered_json_bounded(read_json_file_text(path, "sweep spec"), path);
  } catch (const ScenarioError& e) {
    throw std::invalid_argument(one_line(std::string("sweep ") + e.what()));
  }
  return parse_sweep_spec(doc, path);
}

json cell_scenario(const SweepSpec& spec, const SweepCell& cell) {
  json doc = spec.base;
  for (std::size_t k = 0; k < spec.axes.size(); ++k) set_path(doc, spec.axes[k].key, cell.values[k]);
  if (spec.steps > 0) doc["steps"] = spec.steps;
  return doc;
}

json plan_to_json(const SweepSpec& s) {
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["source"] = s.source;
  j["base"] = s.base_label;
  j["steps"] = s.steps;
  j["axes"] = json::array();
  for (const auto& a : s.axes) j["axes"].push_back({{"key", a.key}, {"name", a.name}, {"values", a.values}});
  j["seeds"] = s.seeds;
  j["cells"] = json::array();
  for (const auto& c : s.cells) j["cells"].push_back({{"index", c.index}, {"id", c.id}, {"folder", c.folder}});
  return j;
}

SweepSpec plan_from_json(const json& j) {
  SweepSpec s;
  try {
    s.name = j.at("name").get<std::string>();
    s.description = j.value("description", "");
    s.source = j.value("source", "");
    s.base_label = j.value("base", "");
    s.steps = j.value("steps", 0L);
    for (const auto& a : j.at("axes")) {
      SweepAxis axis;
      axis.key = a.at("key").get<std::string>();
      axis.name = a.at("name").get<std::string>();
      for (const auto& v : a.at("values")) axis.values.push_back(v);
      s.axes.push_back(std::move(axis));
    }
    for (const auto& v : j.at("seeds")) s.seeds.push_back(v.get<std::uint64_t>());
  } catch (const json::exception& e) {
    throw std::invalid_argument(one_line(std::string("sweep.json: not a sweep plan: ") + e.what()));
  }
  expand(s);
  return s;
}

}  // namespace flockbox
