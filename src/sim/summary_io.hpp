#pragma once
// The writer and the reader that walk summary.json's one key list (sim/run_summary.cpp), and the key lists of
// the blocks other records repeat (sim/mission_record.cpp); the sweep's records read with the same Reader, so
// a missing or mistyped key is named the same way everywhere.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/mission_diagnosis.hpp"
#include "sim/run_summary.hpp"

namespace flockbox::summary_io {

using nlohmann::json;

// One list of the keys (fields() below) walked by a writer and by a reader, so the two cannot disagree.
struct Writer {
  json& j;
  template <class T>
  void field(const char* k, const T& v) { j[k] = v; }
  template <class T>
  void field(const char* k, const std::optional<T>& v) { j[k] = v ? json(*v) : json(); }
  // MissionResult's "never" is −1 in memory and null in the file.
  void negative_is_null(const char* k, const double& v) { j[k] = v >= 0 ? json(v) : json(); }
  template <class T>
  void omittable(const char* k, const std::optional<T>& v) {
    if (v) j[k] = *v;
  }
  template <class F>
  void object(const char* k, F&& f) {
    Writer w{j[k]};
    f(w);
  }
  template <class T, class F>
  void nullable_object(const char* k, const std::optional<T>& v, F&& f) {
    if (!v) {
      j[k] = nullptr;
      return;
    }
    Writer w{j[k]};
    f(w, *v);
  }
  template <class T, class F>
  void omittable_object(const char* k, const std::optional<T>& v, F&& f) {
    if (v) nullable_object(k, v, f);
  }
};

inline std::string shown(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

struct Reader {
  const json& j;
  std::string path;   // "graph.band_exits."
  const std::string& where;

  std::string key(const char* k) const { return path + k; }
  [[noreturn]] void fail(const char* k, const json& v, const std::string& rule) const {
    throw SummaryError(where + ": key '" + key(k) + "' = " + shown(v) + ": " + rule);
  }
  const json* find(const char* k) const {
    const auto it = j.find(k);
    return it == j.end() ? nullptr : &*it;
  }
  const json& need(const char* k) const {
    if (const json* v = find(k)) return *v;
    throw SummaryError(where + ": key '" + key(k) + "' is missing: every summary.json of schema_version " +
                       std::to_string(kSummarySchemaVersion) + " has it (docs/outputs.md)");
  }
  void get(const char* k, const json& v, bool& out) const {
    if (!v.is_boolean()) fail(k, v, "must be true or false");
    out = v.get<bool>();
  }
  void get(const char* k, const json& v, double& out) const {
    if (!v.is_number()) fail(k, v, "must be a number");
    out = v.get<double>();
  }
  void get(const char* k, const json& v, long& out) const {
    if (!v.is_number_integer()) fail(k, v, "must be an integer");
    out = v.get<long>();
  }
  void get(const char* k, const json& v, int& out) const {
    long x = 0;
    get(k, v, x);
    out = static_cast<int>(x);
  }
  void get(const char* k, const json& v, std::uint64_t& out) const {
    if (!v.is_number_unsigned()) fail(k, v, "must be a non-negative integer");
    out = v.get<std::uint64_t>();
  }
  void get(const char* k, const json& v, std::string& out) const {
    if (!v.is_string()) fail(k, v, "must be a string");
    out = v.get<std::string>();
  }
  void get(const char* k, const json& v, std::vector<std::string>& out) const {
    if (!v.is_array()) fail(k, v, "must be an array of strings");
    out.clear();
    for (const json& e : v) {
      if (!e.is_string()) fail(k, v, "must be an array of strings");
      out.push_back(e.get<std::string>());
    }
  }
  template <class T>
  void get(const char* k, const json& v, std::optional<T>& out) const {
    if (v.is_null()) {
      out.reset();
      return;
    }
    T x{};
    get(k, v, x);
    out = x;
  }

  template <class T>
  void field(const char* k, T& out) const { get(k, need(k), out); }
  void negative_is_null(const char* k, double& out) const {
    std::optional<double> v;
    field(k, v);
    out = v.value_or(-1.0);
  }
  template <class T>
  void omittable(const char* k, std::optional<T>& out) const {
    out.reset();
    if (const json* v = find(k)) get(k, *v, out);
  }
  Reader sub(const char* k, const json& v) const {
    if (!v.is_object()) fail(k, v, "must be an object");
    return Reader{v, key(k) + ".", where};
  }
  template <class F>
  void object(const char* k, F&& f) const {
    Reader r = sub(k, need(k));
    f(r);
  }
  template <class T, class F>
  void nullable_object(const char* k, std::optional<T>& out, F&& f) const {
    const json& v = need(k);
    read_optional(k, v, out, f);
  }
  template <class T, class F>
  void omittable_object(const char* k, std::optional<T>& out, F&& f) const {
    out.reset();
    if (const json* v = find(k)) read_optional(k, *v, out, f);
  }
  template <class T, class F>
  void read_optional(const char* k, const json& v, std::optional<T>& out, F&& f) const {
    if (v.is_null()) {
      out.reset();
      return;
    }
    Reader r = sub(k, v);
    out.emplace();
    f(r, *out);
  }
};

// summary.json's "mission" block. `M` is JudgedMission or const JudgedMission.
template <class IO, class M>
void mission_fields(IO& o, M& m) {
  o.field("success", m.success);
  o.field("reached", m.reached);
  o.field("flocked", m.flocked);
  o.field("law_flocked", m.law_flocked);
  o.field("collision_free", m.collision_free);
  o.field("connected", m.connected);
  o.field("deadlock", m.deadlock);
  o.negative_is_null("time_to_source", m.time_to_source);
  o.negative_is_null("leader_alone_time", m.leader_alone_time);
  o.negative_is_null("time_ratio", m.time_ratio);
  o.field("final_flock_error", m.final_flock_error);
  o.field("followers_not_flocked", m.followers_not_flocked);
  o.field("followers_law_not_flocked", m.followers_law_not_flocked);
  o.field("gather_radius", m.gather_radius);
  o.field("final_spread", m.final_spread);
  o.field("leader_progress_final_window", m.leader_progress_end);
  o.field("unreachable", m.unreachable);
  o.field("reachability_decided", m.reachability_decided);
  o.field("blocked_by_band", m.blocked_by_band);
}

// graph.band_exits. `B` is RunSummary::BandExits or its const.
template <class IO, class B>
void band_exits_fields(IO& b, B& e) {
  b.field("lower", e.lower);
  b.field("upper", e.upper);
  b.field("initial_lower", e.initial_lower);
  b.field("initial_upper", e.initial_upper);
  b.field("initial_edges_exited_lower", e.initial_edges_exited_lower);
  b.field("initial_edges_exited_upper", e.initial_edges_exited_upper);
  b.field("lost_line_of_sight", e.lost_line_of_sight);
}

}  // namespace flockbox::summary_io
