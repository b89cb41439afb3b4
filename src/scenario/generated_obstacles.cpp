// "world.clutter" (seeded generators, scenario/clutter_generator.hpp) and "world.map" (occupancy PNGs,
// scenario/occupancy_map.hpp) → s.obstacles. Keys, keep-outs and the report: docs/obstacles.md.
//
// Runs before resolve_initial_conditions (which checks listed and random starts against the final
// obstacle list). Each generator's outcome is written back into the resolved document as a "report"
// object inside its own spec (s.json["world"]["clutter"] / ["map"]), for the reader of
// scenario.resolved.json, and as a typed ObstacleReport in s.obstacle_reports, which the warnings
// use. "report" keys are ignored on input, so a resolved document reloads to the same obstacles.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "field/signal_field.hpp"
#include "scenario/clutter_generator.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/initial_conditions.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/json_reader.hpp"
#include "scenario/occupancy_map.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Seed of clutter layer k: the scenario seed mixed with a constant (independent of the agents' stream).
std::uint64_t clutter_seed(std::uint64_t scenario_seed, std::size_t k) {
  return splitmix64(splitmix64(scenario_seed ^ 0xC1A77E5EEDull) + static_cast<std::uint64_t>(k));
}

[[noreturn]] void fail(const Scenario& s, const std::string& key, const json& value, const std::string& rule) {
  fail_key(s.source_file, key, value, rule);
}

/// "clutter: key 'clutter.density' = 2: rule" → "<file>: key 'world.clutter[1].density' = 2: rule".
[[noreturn]] void rethrow_prefixed(const Scenario& s, const std::string& what, const std::string& own_prefix,
                                   const std::string& key_path) {
  std::string msg = what;
  const std::string head = own_prefix + ": ";
  if (msg.rfind(head, 0) == 0) msg = msg.substr(head.size());
  // The readers name keys "clutter.density" (JsonReader's path), the generators' rules "density": both →
  // key_path.density.
  const std::string tag = "key '";
  if (const auto at = msg.find(tag); at != std::string::npos) {
    const std::size_t k0 = at + tag.size();
    const std::size_t k1 = msg.find('\'', k0);
    const std::string k = msg.substr(k0, k1 == std::string::npos ? std::string::npos : k1 - k0);
    std::string full;
    if (k == own_prefix) full = key_path;
    else if (k.rfind(own_prefix + ".", 0) == 0) full = key_path + k.substr(own_prefix.size());
    else full = key_path + "." + k;
    msg.replace(k0, k.size(), full);
  } else {
    msg = key_path + ": " + msg;
  }
  for (char& c : msg)
    if (c == '\n') c = ' ';
  throw ScenarioError(s.source_file + ": " + msg);
}

std::vector<json> as_list(const Scenario& s, const json& spec, const std::string& key) {
  std::vector<json> out;
  if (spec.is_object()) {
    out.push_back(spec);
  } else if (spec.is_array() && !spec.empty()) {
    for (std::size_t k = 0; k < spec.size(); ++k) {
      if (!spec[k].is_object())
        fail(s, key + "[" + std::to_string(k) + "]", spec[k], "must be an object");
      out.push_back(spec[k]);
    }
  } else {
    fail(s, key, spec, "must be an object or a non-empty array of objects");
  }
  return out;
}

std::string item_key(const std::string& key, const json& spec, std::size_t k) {
  return spec.is_array() ? key + "[" + std::to_string(k) + "]" : key;
}

/// Extra keep-outs from "keep_out": [[x, y, radius], ...] (removed from the spec).
void take_keep_outs(const Scenario& s, json& item, const std::string& key, std::vector<KeepOut>& keep) {
  const auto it = item.find("keep_out");
  if (it == item.end()) return;
  const json v = *it;
  item.erase("keep_out");
  if (!v.is_array()) fail(s, key + ".keep_out", v, "must be an array of [x, y, radius] discs (m)");
  for (const json& d : v) {
    if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() || !d[2].is_number())
      fail(s, key + ".keep_out", d, "each entry must be [x, y, radius] numbers (m)");
    const KeepOut k{Vec2(d[0].get<double>(), d[1].get<double>()), d[2].get<double>()};
    if (!k.center.allFinite() || !(k.radius >= 0.0) || !std::isfinite(k.radius))
      fail(s, key + ".keep_out", d, "needs a finite centre and a finite radius >= 0");
    keep.push_back(k);
  }
}

void add_clutter(Scenario& s, const json& spec, json& resolved) {
  const std::string key = "world.clutter";
  const std::vector<json> items = as_list(s, spec, key);

  // Keep-outs shared by every layer: listed starts and the source.
  std::vector<KeepOut> base;
  const SafetySpec& q = s.safety;
  const double b = q.flockbox.braking.value_or(std::min(-q.a_min, q.a_max));
  if (!s.random_init.enabled) {
    // radius + 2·obstacle_margin + c(v0): the flockbox obstacle invariant c(v0) ≤ distance − margin
    // holds at t = 0 with one margin to spare.
    for (const InitialAgentState& st : s.initial) {
      const double v = std::abs(st.v);
      base.push_back(KeepOut{st.p, s.radius + 2.0 * q.obstacle_margin + v * v / (2.0 * b) + v * s.dt});
    }
  }
  const auto field = make_field(s.field);
  // The flock settles around the source at gradient differences ~d*, i.e. within d*/B metres.
  const double source_r = s.d_star / field->curvature_lower() + s.radius + q.obstacle_margin;
  base.push_back(KeepOut{field->source(), source_r});

  json out_items = json::array();
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string ik = item_key(key, spec, k);
    json item = items[k];
    item.erase("report");  // an output key (resolved documents): ignored on input
    std::vector<KeepOut> keep = base;
    take_keep_outs(s, item, ik, keep);
    ClutterResult r;
    try {
      r = generate_clutter(item, keep, clutter_seed(s.seed, k));
    } catch (const std::invalid_argument& e) {
      rethrow_prefixed(s, e.what(), "clutter", ik);
    } catch (const nlohmann::json::exception& e) {
      fail(s, ik, items[k], std::string("malformed clutter spec: ") + e.what());
    }
    s.obstacles.insert(s.obstacles.end(), r.obstacles.begin(), r.obstacles.end());
    json out = items[k];
    out.erase("report");
    json rep = {{"obstacles", r.obstacles.size()},   {"requested_density", r.requested_density},
                {"achieved_density", r.achieved_density}, {"met", r.met},
                {"attempts", r.attempts},             {"keep_outs", keep.size()},
                {"message", ik + ": " + r.message}};
    if (s.random_init.enabled && q.obstacles && s.random_init.min_gap < q.obstacle_margin) {
      rep["met"] = false;
      rep["message"] = ik + ": " + r.message + "; agents.random.min_gap = " + short_number(s.random_init.min_gap) +
                       " < safety.obstacle_margin = " + short_number(q.obstacle_margin) +
                       ": a random start may begin inside the obstacle margin";
    }
    s.obstacle_reports.push_back({ik, r.obstacles.size(), rep["met"].get<bool>(), rep["message"].get<std::string>()});
    out["report"] = rep;  // recorded in scenario.resolved.json for the reader; ignored on input
    out_items.push_back(out);
  }
  resolved = spec.is_array() ? out_items : out_items[0];
}

/// Relative map paths: the scenario file's folder first, then the working directory.
fs::path resolve_map_path(const Scenario& s, const std::string& key, const json& value) {
  const fs::path p = value.get<std::string>();
  if (p.empty()) fail(s, key, value, "must be a non-empty path to a PNG");
  if (p.is_absolute()) {
    if (!fs::exists(p)) fail(s, key, value, "file not found");
    return p;
  }
  std::vector<fs::path> tried;
  if (!s.source_file.empty()) tried.push_back(fs::path(s.source_file).parent_path() / p);
  tried.push_back(fs::current_path() / p);
  for (const fs::path& c : tried)
    if (fs::exists(c)) return fs::absolute(c).lexically_normal();
  std::string where;
  for (const fs::path& c : tried) where += (where.empty() ? "" : " and ") + c.lexically_normal().string();
  fail(s, key, value, "file not found (relative to the scenario's folder or the working directory: looked at " +
                          where + ")");
}

void add_maps(Scenario& s, const json& spec, json& resolved) {
  const std::string key = "world.map";
  const std::vector<json> items = as_list(s, spec, key);
  // The brief's spellings are accepted as aliases of occupancy_map.hpp's keys.
  static const std::vector<std::pair<std::string, std::string>> kAliases = {
      {"file", "path"}, {"meters_per_pixel", "metres_per_pixel"}, {"simplify", "simplify_tolerance"}};
  json out_items = json::array();
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string ik = item_key(key, spec, k);
    json item = items[k];
    item.erase("report");
    for (const auto& [alias, canon] : kAliases) {
      if (!item.contains(alias)) continue;
      if (item.contains(canon))
        fail(s, ik + "." + alias, item[alias], "give either '" + alias + "' or '" + canon + "', not both");
      item[canon] = item[alias];
      item.erase(alias);
    }
    if (!item.contains("path")) fail(s, ik + ".file", json(), "is required (a PNG path)");
    if (!item["path"].is_string()) fail(s, ik + ".file", item["path"], "must be a string");
    item["path"] = resolve_map_path(s, ik + ".file", item["path"]).string();
    OccupancyPolygons polys;
    try {
      const OccupancyMapDef def = occupancy_map_def_from_json(item);
      polys = load_occupancy_map(def);
    } catch (const std::invalid_argument& e) {
      rethrow_prefixed(s, e.what(), "map", ik);
    }
    s.obstacles.insert(s.obstacles.end(), polys.obstacles.begin(), polys.obstacles.end());
    json out = item;  // canonical keys, absolute path: reloads from any folder on this machine
    std::ostringstream msg;
    msg << ik << ": " << polys.obstacles.size() << " convex pieces from " << polys.dark_pixels
        << " dark pixels (dark area " << short_number(polys.dark_area) << " m^2, piece area " << short_number(polys.piece_area)
        << " m^2, cleanup " << short_number(polys.cleanup_area) << " m^2)";
    s.obstacle_reports.push_back({ik, polys.obstacles.size(), true, msg.str()});
    out["report"] = {{"obstacles", polys.obstacles.size()}, {"dark_pixels", polys.dark_pixels},
                     {"dark_area", polys.dark_area},        {"piece_area", polys.piece_area},
                     {"cleanup_area", polys.cleanup_area},  {"met", true},
                     {"message", msg.str()}};
    out_items.push_back(out);
  }
  resolved = spec.is_array() ? out_items : out_items[0];
}

}  // namespace

void add_generated_obstacles(Scenario& s, const nlohmann::json& clutter_spec, const nlohmann::json& map_spec) {
  auto world = [&]() -> json& {
    if (!s.json.is_object()) s.json = json::object();
    if (!s.json.contains("world") || !s.json["world"].is_object()) s.json["world"] = json::object();
    return s.json["world"];
  };
  if (!clutter_spec.is_null()) {
    json resolved;
    add_clutter(s, clutter_spec, resolved);
    world()["clutter"] = resolved;
  }
  if (!map_spec.is_null()) {
    json resolved;
    add_maps(s, map_spec, resolved);
    world()["map"] = resolved;
  }
  if (static_cast<long>(s.obstacles.size()) > kMaxObstacles)
    throw ScenarioError(s.source_file + ": key 'world' = " + std::to_string(s.obstacles.size()) +
                        " obstacles (listed and generated): at most " + std::to_string(kMaxObstacles) +
                        " (stated input limit)");
}

}  // namespace flockbox
