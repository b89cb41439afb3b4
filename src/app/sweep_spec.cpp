#include "app/sweep_spec.hpp"

#include <algorithm>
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

std::string short_dump(const json& v) {
  std::string s = v.dump();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

[[noreturn]] void bad(const std::string& source, const std::string& key, const std::string& value, const std::string& rule) {
  // one_line: a key from the input may hold a newline (found by the fuzzer); the message stays one line.
  throw std::invalid_argument(one_line("sweep " + source + ": key '" + key + "' = " + value + ": " + rule));
}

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

SweepSpec parse_sweep_spec(const ordered_json& doc, const std::string& source) {
  if (!doc.is_object()) bad(source, "(root)", short_dump(json(doc)), "a sweep spec must be a JSON object");
  static const std::set<std::string> known{"name", "description", "base", "axes", "seeds", "steps",
                                           "horizon", "overrides", "timeout", "keep_traces"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (!known.count(it.key()))
      bad(source, it.key(), short_dump(json(it.value())),
          "unknown key (allowed: name, description, base, axes, seeds, steps|horizon, overrides, timeout, keep_traces)");

  SweepSpec s;
  s.source = source;
  const std::filesystem::path spec_path(source);
  if (doc.contains("name") && !doc["name"].is_string()) bad(source, "name", short_dump(json(doc["name"])), "must be a string");
  s.name = doc.contains("name") ? doc["name"].get<std::string>() : spec_path.stem().string();
  if (!is_safe_name(s.name)) bad(source, "name", "\"" + s.name + "\"", kNameRule);
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) bad(source, "description", short_dump(json(doc["description"])), "must be a string");
    s.description = doc["description"].get<std::string>();
  }

  // Base scenario.
  if (!doc.contains("base")) bad(source, "base", "(missing)", "give a scenario path or an inline scenario object");
  const ordered_json& b = doc["base"];
  if (b.is_string()) {
    std::filesystem::path p = b.get<std::string>();
    if (p.is_relative() && !std::filesystem::exists(p) && spec_path.has_parent_path()) p = spec_path.parent_path() / p;
    s.base_label = p.string();
    try {
      s.base = read_scenario_json(p.string());
    } catch (const std::exception& e) {
      bad(source, "base", "\"" + b.get<std::string>() + "\"", std::string("cannot read the base scenario: ") + e.what());
    }
  } else if (b.is_object()) {
    s.base = json(b);
    s.base_label = source + ":base";
  } else {
    bad(source, "base", short_dump(json(b)), "must be a scenario path or an inline scenario object");
  }
  if (!s.base.is_object()) bad(source, "base", short_dump(s.base), "the base scenario must be a JSON object");

  if (doc.contains("overrides")) {
    const ordered_json& o = doc["overrides"];
    if (!o.is_object()) bad(source, "overrides", short_dump(json(o)), "must be an object {\"dotted.key\": value}");
    for (auto it = o.begin(); it != o.end(); ++it) {
      const std::string rule = check_path(s.base, it.key());
      if (!rule.empty()) bad(source, "overrides." + it.key(), short_dump(json(it.value())), rule);
      set_path(s.base, it.key(), json(it.value()));
    }
  }
  for (const char* k : {"steps", "horizon"})
    if (doc.contains(k)) {
      const auto steps = integer_in_range(json(doc[k]), 1, 100000000);
      if (!doc[k].is_number_integer() || !steps) bad(source, k, short_dump(json(doc[k])), "must be an integer in [1, 1e8]");
      if (s.steps > 0) bad(source, k, short_dump(json(doc[k])), "give either 'steps' or 'horizon', not both");
      s.steps = *steps;
    }
  if (doc.contains("timeout")) {
    if (!doc["timeout"].is_number() || !(doc["timeout"].get<double>() >= 0.0))
      bad(source, "timeout", short_dump(json(doc["timeout"])), "must be a number >= 0 (s per run, 0 = none)");
    s.timeout = doc["timeout"].get<double>();
  }
  if (doc.contains("keep_traces")) {
    if (!doc["keep_traces"].is_boolean()) bad(source, "keep_traces", short_dump(json(doc["keep_traces"])), "must be true or false");
    s.keep_traces = doc["keep_traces"].get<bool>();
  }

  // Axes: {"dotted.key": [values]} in file order, or [{"key", "values", "name"}].
  if (doc.contains("axes")) {
    const ordered_json& a = doc["axes"];
    auto add_axis = [&](const std::string& key, const ordered_json& values, const std::string& name) {
      const std::string where = "axes." + key;
      if (!values.is_array()) bad(source, where, short_dump(json(values)), "must be an array of values");
      if (values.empty()) bad(source, where, "[]", "an axis needs at least one value");
      const std::string rule = check_path(s.base, key);
      if (!rule.empty()) bad(source, where, short_dump(json(values)), rule);
      SweepAxis axis;
      axis.key = key;
      axis.name = name;
      std::set<std::string> seen;
      for (const auto& v : values) {
        if (!seen.insert(json(v).dump()).second) bad(source, where, short_dump(json(values)), "values must be distinct");
        axis.values.push_back(json(v));
      }
      for (const auto& other : s.axes)
        if (other.key == key) bad(source, where, short_dump(json(values)), "the same key appears on two axes");
      s.axes.push_back(std::move(axis));
    };
    if (a.is_object()) {
      for (auto it = a.begin(); it != a.end(); ++it) add_axis(it.key(), it.value(), "");
    } else if (a.is_array()) {
      for (std::size_t i = 0; i < a.size(); ++i) {
        const auto& e = a[i];
        const std::string where = "axes[" + std::to_string(i) + "]";
        if (!e.is_object() || !e.contains("key") || !e["key"].is_string() || !e.contains("values"))
          bad(source, where, short_dump(json(e)), "must be {\"key\": \"dotted.key\", \"values\": [...], \"name\": optional}");
        for (auto it = e.begin(); it != e.end(); ++it)
          if (it.key() != "key" && it.key() != "values" && it.key() != "name")
            bad(source, where + "." + it.key(), short_dump(json(it.value())), "unknown key (allowed: key, values, name)");
        std::string name;
        if (e.contains("name")) {
          if (!e["name"].is_string() || e["name"].get<std::string>().empty())
            bad(source, where + ".name", short_dump(json(e["name"])), "must be a non-empty string");
          name = e["name"].get<std::string>();
        }
        add_axis(e["key"].get<std::string>(), e["values"], name);
      }
    } else {
      bad(source, "axes", short_dump(json(a)), "must be an object {\"dotted.key\": [values]} or an array of axes");
    }
  }
  name_axes(s.axes);
  std::set<std::string> names;
  for (const auto& a : s.axes)
    if (!names.insert(a.name).second) bad(source, "axes." + a.key, a.name, "two axes have the same name");

  // Seeds.
  if (!doc.contains("seeds")) {
    const json& bs = s.base.contains("seed") ? s.base["seed"] : json(1);
    const auto seed = seed_from_json(bs);
    if (!seed) bad(source, "base.seed", short_dump(bs), kSeedRule);
    s.seeds = {*seed};
  } else if (doc["seeds"].is_array()) {
    std::set<std::uint64_t> seen;
    for (const auto& v : doc["seeds"]) {
      const auto seed = seed_from_json(json(v));
      if (!seed) bad(source, "seeds", short_dump(json(doc["seeds"])), "element " + short_dump(json(v)) + ": " + kSeedRule);
      if (!seen.insert(*seed).second) bad(source, "seeds", short_dump(json(doc["seeds"])), "seeds must be distinct");
      s.seeds.push_back(*seed);
    }
    if (s.seeds.empty()) bad(source, "seeds", "[]", "needs at least one seed");
  } else if (doc["seeds"].is_object()) {
    const ordered_json& o = doc["seeds"];
    for (auto it = o.begin(); it != o.end(); ++it)
      if (it.key() != "count" && it.key() != "start")
        bad(source, "seeds." + it.key(), short_dump(json(it.value())), "unknown key (allowed: count, start)");
    if (!o.contains("count") || !o["count"].is_number_integer() || o["count"].get<long long>() < 1 ||
        o["count"].get<long long>() > 1000000)
      bad(source, "seeds.count", o.contains("count") ? short_dump(json(o["count"])) : "(missing)", "must be an integer in [1, 1e6]");
    std::uint64_t start = 1;
    const std::uint64_t count = o["count"].get<std::uint64_t>();
    if (o.contains("start")) {
      const ordered_json& st = o["start"];
      const auto seed = seed_from_json(json(st));
      if (!seed) bad(source, "seeds.start", short_dump(json(st)), kSeedRule);
      start = *seed;
      if (start > std::numeric_limits<std::uint64_t>::max() - (count - 1))
        bad(source, "seeds.start", short_dump(json(st)), "start + count - 1 must be <= 2^64 - 1");
    }
    for (std::uint64_t k = 0; k < count; ++k) s.seeds.push_back(start + k);
  } else {
    bad(source, "seeds", short_dump(json(doc["seeds"])), "must be [seeds...] or {\"count\": N, \"start\": S}");
  }

  (void)count_cells(s);  // refuse an impossible plan before validating or expanding anything
  // The base must be a valid scenario before anything runs.
  json check = s.base;
  if (s.steps > 0) check["steps"] = s.steps;
  check["seed"] = s.seeds.front();
  try {
    validate_scenario(check, s.base_label);
  } catch (const std::exception& e) {
    bad(source, "base", "\"" + s.base_label + "\"", std::string("invalid base scenario: ") + e.what());
  }
  expand(s);
  return s;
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
