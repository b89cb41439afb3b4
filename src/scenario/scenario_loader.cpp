#include "scenario/scenario_loader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/random.hpp"
#include "io/atomic_file.hpp"
#include "scenario/cross_key_rules.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/initial_conditions.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/json_input.hpp"
#include "scenario/json_reader.hpp"
#include "scenario/key_table.hpp"
#include "scenario/memory_estimate.hpp"
#include "scenario/reachability.hpp"
#include "scenario/scenario_schema.hpp"

namespace flockbox {
namespace {

std::string fmt(double x) { return format_number(x); }

nlohmann::json* find_dotted(nlohmann::json& doc, const std::string& dotted) {
  nlohmann::json* cur = &doc;
  std::stringstream in(dotted);
  for (std::string part; std::getline(in, part, '.');) {
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
  }
  return cur;
}

// Old spellings (key_renames(), and "0 = auto" for safety.braking / safety.margin) are rewritten to the
// current ones, each with one warning line; giving both spellings is an error.
nlohmann::json upgrade_old_spellings(const nlohmann::json& given, const std::string& source,
                                     std::vector<std::string>& notes) {
  nlohmann::json doc = given;
  for (const char* key : {"braking", "margin"}) {
    nlohmann::json* v = find_dotted(doc, std::string("safety.") + key);
    if (!v || !v->is_number() || v->get<double>() != 0.0) continue;
    doc["safety"].erase(key);
    notes.push_back(std::string("key 'safety.") + key + "' = 0 is deprecated: leave the key out for auto (0 is refused next release)");
  }
  for (const KeyRename& rn : key_renames()) {
    nlohmann::json* old = find_dotted(doc, rn.old_key);
    if (!old) continue;
    if (find_dotted(doc, rn.new_key))
      throw ScenarioError(source + ": key '" + rn.old_key + "' = " + short_json(*old) + ": an old spelling of '" +
                          rn.new_key + "', which is given too: give only '" + rn.new_key + "'");
    const nlohmann::json value = *old;
    const std::string key = rn.old_key;
    const auto dot = key.rfind('.');
    find_dotted(doc, key.substr(0, dot))->erase(key.substr(dot + 1));
    set_dotted(doc, rn.new_key, value);
    notes.push_back("key '" + key + "' is deprecated: read as '" + rn.new_key + "' (" + rn.why +
                    "); the old spelling loads for one release");
  }
  return doc;
}

// agents: the listed start or the random one (agents.random, on when given).
void read_random_start(JsonReader& agents, Scenario& s) {
  s.random_init.enabled = read_present_section(agents, "random", random_start_keys(), s.random_init);
}

void read_safety_subsections(JsonReader& safety, SafetySpec& q) {
  read_section(safety, "liveness", liveness_keys(), q.liveness);
  read_section(safety, "flockbox", flockbox_keys(), q.flockbox, SectionPresence::kOptional, "",
               [](JsonReader& fb, SafetySpec::Flockbox& f) { read_section(fb, "robust", robust_keys(), f.robust); });
  read_section(safety, "navigation", navigation_keys(), q.liveness.navigation, SectionPresence::kOptional, "",
               [&q](JsonReader& nav, NavigationOptions&) { read_rows(nav, corridor_keys(), q.liveness.corridor); });
  read_section(safety, "trail", trail_keys(), q.liveness.trail, SectionPresence::kOptional);
  read_section(safety, "squeeze", squeeze_keys(), q.liveness.squeezing, SectionPresence::kOptional);
  read_section(safety, "routing", routing_keys(), q.liveness.routing, SectionPresence::kOptional);
  read_section(safety, "backtrack", backtrack_keys(), q.liveness.backtrack, SectionPresence::kOptional);
}

// The sections of a scenario document, in document order, each through its key table.
void read_sections(JsonReader& root, Scenario& s) {
  read_rows(root, root_keys(), s);
  read_section(root, "field", field_keys(), s.field);
  read_section(root, "agents", agents_keys(), s, SectionPresence::kRequired, "key 'agents' is required", read_random_start);
  read_section(root, "leader", leader_keys(), s);
  read_section(root, "followers", followers_keys(), s, SectionPresence::kRequired,
               "key 'followers' is required (law, d_star and gains)");
  read_section(root, "graph", graph_keys(), s, SectionPresence::kRequired,
               "key 'graph' is required ({\"type\": \"dynamic\", \"r\": ...} or {\"type\": \"complete\"})");
  read_section(root, "safety", safety_keys(), s.safety, SectionPresence::kOptional, "", read_safety_subsections);
  read_section(root, "actuation", actuation_world_keys(), s.world, SectionPresence::kOptional, "",
               [&s](JsonReader& r, WorldDef&) { read_rows(r, actuation_keys(), s); });
  read_section(root, "world", world_keys(), s, SectionPresence::kOptional, "", [](JsonReader& r, Scenario& sc) {
    sc.arena.enabled = read_present_section(r, "arena", arena_keys(), sc.arena);
  });
  read_section(root, "sensing", sensing_keys(), s.sensing, SectionPresence::kOptional, "",
               [&s](JsonReader& r, GradientNoiseDef&) { read_rows(r, sensing_seed_keys(), s); });
  read_section(root, "comm", comm_keys(), s.radio, SectionPresence::kOptional, "",
               [](JsonReader& r, CommDef& c) { read_section(r, "burst_loss", burst_loss_keys(), c); });
  read_section(root, "metrics", metrics_keys(), s);
  read_section(root, "render", render_keys(), s.render);
  root.finish();
}

}  // namespace

bool is_safe_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.front() == '.' || name.front() == '-') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
  });
}

nlohmann::json read_scenario_json(const std::string& path) {
  nlohmann::json doc = parse_json_bounded(read_json_file_text(path, "scenario file"), path);
  if (!doc.is_object())
    throw ScenarioError(path + ": key '<root>' = " + short_json(doc) + ": a scenario must be a JSON object {...}");
  return doc;
}

void set_dotted(nlohmann::json& doc, const std::string& dotted_key, const nlohmann::json& value) {
  nlohmann::json* cur = &doc;
  size_t start = 0;
  while (true) {
    const size_t dot = dotted_key.find('.', start);
    const std::string part = dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ScenarioError("override '" + dotted_key + "': empty key part");
    if (!cur->is_object()) throw ScenarioError("override '" + dotted_key + "': '" + part + "' is inside a non-object");
    if (dot == std::string::npos) {
      (*cur)[part] = value;
      return;
    }
    if (!cur->contains(part) || (*cur)[part].is_null()) (*cur)[part] = nlohmann::json::object();
    cur = &(*cur)[part];
    start = dot + 1;
  }
}

void apply_overrides(nlohmann::json& doc, const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) {
    const size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0) throw ScenarioError("--set '" + a + "': expected key=value");
    const std::string key = a.substr(0, eq);
    const std::string val = a.substr(eq + 1);
    nlohmann::json v;
    try {
      v = parse_json_bounded(val, "--set " + key);
    } catch (const ScenarioError& e) {
      if (!val.empty() && (val.front() == '{' || val.front() == '[')) throw;  // meant as JSON: say why not
      if (std::string(e.what()).find("number out of range") != std::string::npos)  // 1e999: a number, too big
        throw ScenarioError("--set: key '" + key + "' = " + val +
                            ": number out of range (a JSON number must be a finite double, |x| <= 1.8e308)");
      v = val;  // bare words are strings: --set safety.filter=paper
    }
    set_dotted(doc, key, v);
  }
}

Scenario load_scenario(const nlohmann::json& given, const std::string& source) {
  Scenario s;
  s.source_file = source;
  const nlohmann::json doc = upgrade_old_spellings(given, source, s.deprecations);
  JsonReader root(doc, "", source);
  read_sections(root, s);
  resolve_run_risk(s, doc, root);
  check_cross_key_rules(s, root);
  s.json = root.resolved();

  // --- derived: the noise and radio streams follow the run's seed unless sensing.noise_seed is given ---
  s.sensing.seed = s.noise_seed.value_or(splitmix64(s.seed ^ 0x6e6f697365ull));
  s.radio.seed = splitmix64(s.seed ^ 0x636f6d6dull);
  // Obstacles from clutter/map generators, then initial states.
  add_generated_obstacles(s, s.clutter_spec, s.map_spec);
  resolve_initial_conditions(s);
  // Last: the estimate needs the initial states (the edges of the initial graph).
  const MemoryEstimate memory = estimate_memory(s, static_cast<double>(s.memory_limit_mb));
  if (const std::string why = memory_refusal(memory, s.memory_limit_mb); !why.empty())
    throw ScenarioError(source + ": scenario '" + s.name + "' (" + std::to_string(s.n) + " agents) " + why);
  return s;
}

std::vector<std::string> scenario_warnings(const Scenario& s, const Reachability* reach) {
  std::vector<std::string> w = s.deprecations;
  if (!s.certificate_start.empty()) w.push_back("key 'agents.initial' = " + s.certificate_start);
  // Clutter layers and maps that could not meet their target (the generator says so instead of hanging).
  for (const ObstacleReport& r : s.obstacle_reports)
    if (!r.met) w.push_back(r.message);
  // The source: inside an obstacle, or out of reach of one disc of the agents' radius from the leader's
  // start (the grid of scenario/reachability.hpp). Such a run is no test of a controller; it is kept
  // runnable (a blocked source is a scenario of its own) but said by name here.
  const Vec2 src = s.field.center;
  const std::string at = "key 'field.center' = [" + fmt(src.x()) + ", " + fmt(src.y()) + "]";
  bool inside = false;
  for (std::size_t k = 0; k < s.obstacles.size() && !inside; ++k)
    if (distance_to_obstacle(s.obstacles[k], src) < 0.0) {
      inside = true;
      w.push_back(at + ": the source lies inside obstacle " + std::to_string(k) +
                  " (listed and generated obstacles, in order): no agent can reach it");
    }
  if (!inside && !s.initial.empty() && (!s.obstacles.empty() || s.arena.enabled)) {
    const Reachability r = reach ? *reach : source_reachability(s);
    if (r.decided && !r.reachable)
      w.push_back(at + ": the source is unreachable for a disc of radius " + fmt(s.radius) +
                  " m from the leader's start (within metrics.source_tolerance = " + fmt(s.source_tolerance) + " m)");
  }
  const auto field = make_field(s.field);
  const double A = field->curvature_upper();
  const double need = 2.0 * s.radius * A;
  if (s.safety.d_r < need) {
    w.push_back("radius rule does not hold: agents of radius " + fmt(s.radius) + " m can touch while mu_ij > d_r = " +
                fmt(s.safety.d_r) + "; collision freedom from the band needs d_r >= 2*radius*A = " + fmt(need) +
                " (A = sup curvature = " + fmt(A) + ", = 4*radius*lambda_max(H) for the quadratic field)");
  }
  return w;
}

void validate_scenario(const nlohmann::json& doc, const std::string& source) {
  (void)load_scenario(doc, source);
}

}  // namespace flockbox
