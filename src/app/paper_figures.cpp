#include "flockbox_source_dir.hpp"
#include "app/paper_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "render/frame.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"
#include "scenario/reachability.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/reference_run.hpp"
#include "sim/simulation.hpp"
#include "sim/summary.hpp"

namespace flockbox::paper {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kPanelW = 560, kPanelH = 440;

std::string num(double x, int prec = 3) {
  std::ostringstream s;
  s.precision(prec);
  s << x;
  return s.str();
}
std::string edge_name(const Edge& e) {
  std::ostringstream s;
  s << '(' << e.i << ',' << e.j << ')';
  return s.str();
}

double wrap_angle(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

int components_of(int n, const std::vector<Edge>& edges) {
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  };
  int comps = n;
  for (const Edge& e : edges) {
    const int a = find(e.i), b = find(e.j);
    if (a != b) {
      parent[static_cast<size_t>(a)] = b;
      --comps;
    }
  }
  return comps;
}

bool filter_on(const Scenario& s) { return s.safety.traits().filters; }

}  // namespace

std::function<void(const Simulation&, bool)> trace_observer(Trace& trace, int every) {
  if (every < 1) throw std::invalid_argument("trace_observer: every = " + std::to_string(every) + " (need >= 1)");
  return [&trace, every](const Simulation& sim, bool last) {
    const SimData& d = sim.data();
    if (trace.samples.empty()) trace.scenario = sim.scenario();
    if (d.step % every != 0 && !last) return;
    Sample s;
    s.step = d.step;
    s.t = d.t;
    s.agents = d.agents;
    s.directed = d.directed;
    s.graph = d.edges;
    trace.samples.push_back(std::move(s));
  };
}

Trace simulate(const nlohmann::json& doc, const std::vector<std::string>& overrides, int every, const std::string& label) {
  nlohmann::json d = doc;
  apply_overrides(d, overrides);
  const Scenario s = load_scenario(d, label);
  Simulation sim(s);
  Trace tr;
  auto obs = trace_observer(tr, every);
  while (!sim.done()) {
    sim.step();
    obs(sim, sim.done());
  }
  const Reachability reach = source_reachability(s);
  tr.summary = make_summary(sim, judge_mission(sim, leader_alone_time_to_source(s), reach), scenario_warnings(s, &reach));
  return tr;
}

nlohmann::json read_paper_scenario(const std::filesystem::path& path) {
  std::filesystem::path p = path;
  if (p.is_relative() && !std::filesystem::exists(p)) {
    const char* env = std::getenv("FLOCKBOX_SOURCE_DIR");
    const std::filesystem::path root = env && *env ? std::filesystem::path(env) : std::filesystem::path(FLOCKBOX_SOURCE_DIR);
    p = root / path;
  }
  return read_scenario_json(p.string());
}

const EdgeLife* find_edge(const Metrics& m, int i, int j) {
  if (i > j) std::swap(i, j);
  for (const EdgeLife& e : m.edges)
    if (e.e.i == i && e.e.j == j) return &e;
  return nullptr;
}

namespace {

using EioLogs = std::vector<std::vector<std::pair<double, double>>>;  // per agent: (t, log |e_io|)

// μ, h and γ over one sample's edges.
void measure_sample_edges(Metrics& m, const Sample& smp, const Scenario& s, bool on) {
  bool below = false, hneg = false;
  for (const EdgeData& e : smp.directed) {
    if (e.i < e.j) {
      m.min_mu = std::min(m.min_mu, e.mu);
      m.max_mu = std::max(m.max_mu, e.mu);
      if (e.mu <= s.safety.d_r) below = true;
    }
    m.min_h = std::min(m.min_h, e.h);
    if (e.h <= 0) hneg = true;
    if (on) {
      m.min_gamma = std::min(m.min_gamma, e.gamma);
      m.max_gamma = std::max(m.max_gamma, e.gamma);
    }
  }
  m.steps_mu_le_dr += below ? 1 : 0;
  m.steps_h_le_0 += hneg ? 1 : 0;
}

void measure_sample_graph(Metrics& m, const Sample& smp, const Scenario& s, bool first) {
  if (components_of(s.n, smp.graph) > 1) m.always_connected = false;
  if (first) {
    m.initially_connected = components_of(s.n, smp.graph) == 1;
    m.initially_complete = static_cast<int>(smp.graph.size()) == s.n * (s.n - 1) / 2;
    m.initial_edge_count = static_cast<int>(smp.graph.size());
  }
}

// Sample k of `count`: new edges are born, missing ones break (once).
void track_edge_lives(std::map<Edge, EdgeLife>& life, const Sample& smp, std::size_t k, std::size_t count) {
  for (const Edge& e : smp.graph) {
    auto it = life.find(e);
    if (it == life.end()) {
      EdgeLife l;
      l.e = e;
      l.initial = k == 0;
      l.first_seen = smp.t;
      life.emplace(e, l);
    }
  }
  for (auto& [e, l] : life) {
    const bool present = std::binary_search(smp.graph.begin(), smp.graph.end(), e);
    if (!present && l.first_break < 0) l.first_break = smp.t;
    if (k + 1 == count) l.present_at_end = present;
  }
}

void measure_sample_agents(Metrics& m, const Sample& smp, const Scenario& s, bool on, bool first, double fit_until,
                           double fit_floor, EioLogs& logs) {
  const Vec2 src = s.field.center;
  double sum_off = 0.0;
  for (int i = 0; i < s.n; ++i) {
    const AgentData& a = smp.agents[static_cast<size_t>(i)];
    if (on) {
      m.max_abs_a = std::max(m.max_abs_a, std::abs(a.a_cmd));
      m.max_abs_omega = std::max(m.max_abs_omega, std::abs(a.omega_cmd));
      m.max_a_violation = std::max({m.max_a_violation, s.safety.a_min - a.a_cmd, a.a_cmd - s.safety.a_max});
      m.max_omega_violation =
          std::max({m.max_omega_violation, s.safety.omega_min - a.omega_cmd, a.omega_cmd - s.safety.omega_max});
    }
    if (i == s.leader) {
      const double dist = (a.p - src).norm();
      if (first) m.leader_initial_distance = dist;
      m.leader_final_distance = dist;
      if (m.time_to_source < 0 && dist <= s.source_tolerance) m.time_to_source = smp.t;
      continue;
    }
    if (first) m.initial_max_flock_err = std::max(m.initial_max_flock_err, a.flock_err);
    if (s.law == FlockingLaw::kOrientationFree) {
      sum_off += std::abs(a.mu_i - a.mu_io);
      if (smp.t <= fit_until + 1e-12 && std::abs(a.e_io) >= fit_floor)
        logs[static_cast<size_t>(i)].push_back({smp.t, std::log(std::abs(a.e_io))});
    }
  }
  if (s.law == FlockingLaw::kOrientationFree) {
    m.min_sum_offset_error = std::min(m.min_sum_offset_error, sum_off);
    m.max_sum_offset_error = std::max(m.max_sum_offset_error, sum_off);
  }
}

void tally_edge_lives(Metrics& m, const std::map<Edge, EdgeLife>& life) {
  for (const auto& [e, l] : life) {
    m.edges.push_back(l);
    if (l.initial) {
      m.initial_edges_broken += l.first_break >= 0 ? 1 : 0;
    } else {
      ++m.new_edges;
      m.new_edges_broken += l.first_break >= 0 ? 1 : 0;
    }
  }
}

// Least-squares slope of log |e_io| over t, negated: the exponential decay rate.
double eio_decay_rate(const std::vector<std::pair<double, double>>& pts) {
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (const auto& [t, y] : pts) {
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
  }
  const double nn = static_cast<double>(pts.size());
  return -(nn * sty - st * sy) / (nn * stt - st * st);
}

void measure_final_followers(Metrics& m, const Sample& last, const Scenario& s, const EioLogs& logs) {
  m.t_final = last.t;
  m.final_min_etilde = 1e300;
  for (int i = 0; i < s.n; ++i) {
    if (i == s.leader) continue;
    const AgentData& a = last.agents[static_cast<size_t>(i)];
    const double et = a.e_tilde.norm();
    m.final_max_etilde = std::max(m.final_max_etilde, et);
    m.final_min_etilde = std::min(m.final_min_etilde, et);
    m.final_max_abs_eio = std::max(m.final_max_abs_eio, std::abs(a.e_io));
    m.final_max_flock_err = std::max(m.final_max_flock_err, a.flock_err);
    m.final_max_abs_omega_cmd = std::max(m.final_max_abs_omega_cmd, std::abs(a.omega_cmd));
    m.final_max_abs_v = std::max(m.final_max_abs_v, std::abs(a.v));
    if (a.mu_tilde.norm() > 1e-12)
      m.final_max_heading_misalignment = std::max(
          m.final_max_heading_misalignment, std::abs(wrap_angle(std::atan2(a.mu_tilde.y(), a.mu_tilde.x()) - a.theta)));
    const auto& pts = logs[static_cast<size_t>(i)];
    if (s.law == FlockingLaw::kOrientationFree && pts.size() >= 3) m.eio_rate.push_back(eio_decay_rate(pts));
  }
}

}  // namespace

Metrics measure(const Trace& tr, double fit_until, double fit_floor) {
  Metrics m;
  if (tr.samples.empty()) return m;
  const Scenario& s = tr.scenario;
  const bool on = filter_on(s);
  std::map<Edge, EdgeLife> life;
  EioLogs logs(static_cast<size_t>(s.n));
  m.min_sum_offset_error = 1e300;
  for (size_t k = 0; k < tr.samples.size(); ++k) {
    const Sample& smp = tr.samples[k];
    measure_sample_edges(m, smp, s, on);
    measure_sample_graph(m, smp, s, k == 0);
    track_edge_lives(life, smp, k, tr.samples.size());
    measure_sample_agents(m, smp, s, on, k == 0, fit_until, fit_floor, logs);
  }
  if (s.law != FlockingLaw::kOrientationFree) m.min_sum_offset_error = 0.0;
  tally_edge_lives(m, life);
  measure_final_followers(m, tr.samples.back(), s, logs);
  if (tr.summary) {
    m.contacts = tr.summary->contacts.agent_agent;
    m.min_surface_gap = tr.summary->contacts.min_surface_gap.value_or(0.0);
  }
  // Unseen minima (still at their 1e300 start) read as 0.
  if (m.min_mu > 1e299) m.min_mu = 0.0;
  if (m.min_h > 1e299) m.min_h = 0.0;
  if (m.min_gamma > 1e299) m.min_gamma = 0.0;
  if (m.min_sum_offset_error > 1e299) m.min_sum_offset_error = 0.0;
  return m;
}

std::vector<ClaimRow> evaluate_claims(const std::string& fig, const Trace& tr, const Metrics& m) {
  const Scenario& s = tr.scenario;
  std::vector<ClaimRow> rows;
  const std::string band = "min μ = " + num(m.min_mu, 4) + ", max μ = " + num(m.max_mu, 4) + "; steps with μ ≤ d_r: " +
                           std::to_string(m.steps_mu_le_dr) + " of " + std::to_string(tr.samples.size());
  auto broken_list = [&](bool initial) {
    std::string out;
    for (const EdgeLife& e : m.edges)
      if (e.initial == initial && e.first_break >= 0) out += (out.empty() ? "" : ", ") + edge_name(e.e) + " at t = " + num(e.first_break) + " s";
    return out.empty() ? std::string("none") : out;
  };
  const std::string box = "max |a*| = " + num(m.max_abs_a) + " (box [" + num(s.safety.a_min) + ", " + num(s.safety.a_max) +
                          "]), max |ω*| = " + num(m.max_abs_omega) + " (box [" + num(s.safety.omega_min) + ", " +
                          num(s.safety.omega_max) + "])";
  const bool box_ok = m.max_a_violation <= 1e-9 && m.max_omega_violation <= 1e-9;
  if (fig == "fig3") {
    std::string rates;
    bool ok = !m.eio_rate.empty();
    for (double r : m.eio_rate) {
      rates += (rates.empty() ? "" : ", ") + num(r, 4);
      ok = ok && std::abs(r - s.K_f) <= 0.1 * s.K_f;
    }
    rows.push_back({"e_io(t) = e^{−K_f t} e_io(0), K_f = " + num(s.K_f), "fitted decay rates of |e_io| (followers): " + rates, ok});
    rows.push_back({"flocking cohesion: e_io → 0", "final max |e_io| = " + num(m.final_max_abs_eio), m.final_max_abs_eio < 1e-3});
    rows.push_back({"the offset measurement error μ_i − μ_io exists in the whole motion",
                    "Σ_i |μ_i − μ_io| stays in [" + num(m.min_sum_offset_error) + ", " + num(m.max_sum_offset_error) + "]",
                    m.min_sum_offset_error > 1e-3});
  } else if (fig == "fig4") {
    rows.push_back({"‖ẽ_i‖ → 0", "max ‖ẽ_i‖: " + num(m.initial_max_flock_err) + " at t = 0 → " + num(m.final_max_etilde) +
                                    " at t = " + num(m.t_final) + " s",
                    m.final_max_etilde < 1e-2});
    rows.push_back({"headings (green) align with the neighbours' gradient difference μ̃_i (red)",
                    "final max ∠(o_i, μ̃_i) = " + num(m.final_max_heading_misalignment * 180 / std::numbers::pi) + "°",
                    m.final_max_heading_misalignment < 1.0 * std::numbers::pi / 180});
  } else if (fig == "fig5") {
    rows.push_back({"initial graph connected (r = " + num(s.r) + ")",
                    std::to_string(m.initial_edge_count) + " edges at t = 0" + (m.initially_complete ? " (complete)" : ""),
                    m.initially_connected});
    rows.push_back({"without safety some agents get too close (μ_ij → 0; here below d_r = " + num(s.safety.d_r) + ")",
                    "min μ_ij = " + num(m.min_mu, 4) + "; Box2D contacts: " + std::to_string(m.contacts) +
                        " (min surface gap " + num(m.min_surface_gap) + " m)",
                    m.min_mu < s.safety.d_r});
    rows.push_back({"the flocking error ‖ẽ_i‖ converges", "max ‖ẽ_i‖: " + num(m.initial_max_flock_err) + " → " +
                                                               num(m.final_max_etilde) + " at t = " + num(m.t_final) + " s",
                    m.final_max_etilde < 0.02 * m.initial_max_flock_err});
  } else if (fig == "fig6" || fig == "fig8") {
    const int left_at_r = m.initial_edges_broken + m.new_edges_broken;
    rows.push_back({"d_r < μ_ij < r on every connected pair at all times (d_r = " + num(s.safety.d_r) + ", r = " + num(s.r) + ")",
                    band + "; edges that reached μ = r and broke: " + std::to_string(left_at_r),
                    m.min_mu > s.safety.d_r && m.max_mu < s.r && m.steps_mu_le_dr == 0 && left_at_r == 0});
    if (fig == "fig6")
      rows.push_back({"collision-free (agent radius " + num(s.radius) + " m)",
                      "Box2D contacts: " + std::to_string(m.contacts) + ", min surface gap " + num(m.min_surface_gap, 4) + " m",
                      m.contacts == 0 && m.min_surface_gap > 0});
    rows.push_back({"h_ij > 0 for every connected pair",
                    "min h = " + num(m.min_h, 4) + " (recorded while the edge exists); steps with some h ≤ 0: " +
                        std::to_string(m.steps_h_le_0) + "; edges whose h reached 0 at μ = r (broke): " + std::to_string(left_at_r),
                    m.min_h > 0 && left_at_r == 0});
    const long infeasible = tr.summary ? tr.summary->safety.degenerate.infeasible : 0;
    if (s.safety.traits().reports_gamma)
      rows.push_back({"γ*_ij ≥ 0", "γ* ∈ [" + num(m.min_gamma) + ", " + num(m.max_gamma) + "] (unbounded: ~1/h)", m.min_gamma >= 0});
    else
      rows.push_back({"γ*_ij ≥ 0", "no γ in this filter", true, false});
    rows.push_back({"the QP is feasible at all times (Theorem thm:feasibility)",
                    "agent-steps with an infeasible QP (→ brake): " + std::to_string(infeasible), infeasible == 0});
    rows.push_back({"a*, ω* inside the admissible box", box, box_ok});
    if (fig == "fig6") {
      rows.push_back({"followers settle (ω* = 0) with some ‖ẽ_i‖ ≠ 0 (Lemma lemma:equil)",
                      "at t = " + num(m.t_final) + " s: max ‖ẽ_i‖ = " + num(m.final_max_etilde) + ", max |ω*| = " +
                          num(m.final_max_abs_omega_cmd) + ", max |v| = " + num(m.final_max_abs_v),
                      m.final_max_etilde > 0.05 && m.final_max_abs_omega_cmd < 1e-2 && m.final_max_abs_v < 1e-2});
    } else {
      rows.push_back({"no initial edge breaks (connectivity preserved)",
                      std::to_string(m.initial_edges_broken) + " of " + std::to_string(m.initial_edge_count) +
                          " initial edges broke: " + broken_list(true) + (m.always_connected ? "; graph stayed connected" : "; graph DISCONNECTED"),
                      m.initial_edges_broken == 0 && m.always_connected});
      const EdgeLife* l03 = find_edge(m, s.leader, 3);
      rows.push_back({"leader and follower 3 (paper: No. 4) stay connected",
                      l03 ? (l03->first_break >= 0 ? "edge " + edge_name(l03->e) + " broke at t = " + num(l03->first_break) + " s"
                                                   : "edge " + edge_name(l03->e) + " kept")
                          : "no such edge",
                      l03 && l03->first_break < 0});
      std::string fresh;
      for (const EdgeLife& e : m.edges)
        if (!e.initial) fresh += (fresh.empty() ? "" : ", ") + edge_name(e.e) + " at t = " + num(e.first_seen) + " s";
      rows.push_back({"new edges form and are kept", std::to_string(m.new_edges) + " new edges" +
                                                         (fresh.empty() ? "" : " (" + fresh + ")") + ", " +
                                                         std::to_string(m.new_edges_broken) + " of them broke later",
                      m.new_edges > 0 && m.new_edges_broken == 0});
      rows.push_back({"the leader reaches the source (within " + num(s.source_tolerance) + " m)",
                      m.time_to_source >= 0 ? "reached at t = " + num(m.time_to_source) + " s; final distance " + num(m.leader_final_distance, 3) + " m"
                                            : "not reached by t = " + num(m.t_final) + " s; distance " + num(m.leader_initial_distance) +
                                                  " m → " + num(m.leader_final_distance) + " m",
                      m.time_to_source >= 0});
      rows.push_back({"flocking: e_io → 0", "final max |e_io| = " + num(m.final_max_abs_eio), m.final_max_abs_eio < 1e-3});
    }
  } else if (fig == "fig7") {
    rows.push_back({"initial graph connected but incomplete (r = " + num(s.r) + ")",
                    std::to_string(m.initial_edge_count) + " of " + std::to_string(s.n * (s.n - 1) / 2) + " edges at t = 0",
                    m.initially_connected && !m.initially_complete});
    const EdgeLife* l03 = find_edge(m, s.leader, 3);
    rows.push_back({"the leader–follower edge (1,4) [here (0,3)] breaks around t = 1 s",
                    l03 && l03->first_break >= 0 ? "edge (0,3) breaks at t = " + num(l03->first_break) + " s" : "edge (0,3) never breaks",
                    l03 && l03->first_break >= 0.5 && l03->first_break <= 1.5});
    int leader_edges = 0;
    for (const Edge& e : tr.samples.back().graph) leader_edges += (e.i == s.leader || e.j == s.leader) ? 1 : 0;
    rows.push_back({"at t = 10 s the followers reach the leader through a single edge",
                    std::to_string(leader_edges) + " leader edge(s) at t = " + num(m.t_final) + " s; initial edges broken: " +
                        broken_list(true),
                    leader_edges == 1});
    rows.push_back({"flocking: e_io → 0", "final max |e_io| = " + num(m.final_max_abs_eio), m.final_max_abs_eio < 1e-3});
  }
  return rows;
}

// ----------------------------------------------------------------------------------------------
// Panels.
namespace {

using AgentFn = std::function<double(const AgentData&)>;

size_t stride_of(const Trace& tr, size_t max_points = 1500) {
  return std::max<size_t>(1, tr.samples.size() / max_points);
}

std::string agent_label(const Scenario& s, int i) { return i == s.leader ? "leader 0" : "agent " + std::to_string(i); }

std::vector<render::Series> agent_series(const Trace& tr, const AgentFn& f, bool followers_only) {
  const Scenario& s = tr.scenario;
  std::vector<render::Series> out;
  const size_t st = stride_of(tr);
  for (int i = 0; i < s.n; ++i) {
    if (followers_only && i == s.leader) continue;
    render::Series ser;
    ser.label = agent_label(s, i);
    ser.color = i == s.leader ? render::Color{220, 30, 30, 255} : render::categorical(i);
    for (size_t k = 0; k < tr.samples.size(); k += st) {
      ser.xs.push_back(tr.samples[k].t);
      ser.ys.push_back(f(tr.samples[k].agents[static_cast<size_t>(i)]));
    }
    out.push_back(std::move(ser));
  }
  return out;
}

using EdgeFn = std::function<double(const EdgeData&)>;
/// One series per edge; `directed` keeps (i, j) and (j, i) apart, else the i < j view. NaN where absent.
std::vector<render::Series> edge_series(const Trace& tr, const EdgeFn& f, bool directed) {
  std::map<std::pair<int, int>, size_t> index;
  std::vector<render::Series> out;
  const size_t st = stride_of(tr);
  size_t col = 0;
  for (size_t k = 0; k < tr.samples.size(); k += st)
    for (const EdgeData& e : tr.samples[k].directed)
      if ((directed || e.i < e.j) && !index.count({e.i, e.j})) {
        index[{e.i, e.j}] = 0;
      }
  for (auto& [key, idx] : index) {
    idx = col++;
    render::Series ser;
    ser.label = "edge (" + std::to_string(key.first) + "," + std::to_string(key.second) + ")";
    ser.color = render::categorical(static_cast<int>(idx));
    out.push_back(std::move(ser));
  }
  for (size_t k = 0; k < tr.samples.size(); k += st) {
    for (auto& ser : out) {
      ser.xs.push_back(tr.samples[k].t);
      ser.ys.push_back(kNaN);
    }
    for (const EdgeData& e : tr.samples[k].directed) {
      auto it = index.find({e.i, e.j});
      if (it != index.end()) out[it->second].ys.back() = f(e);
    }
  }
  return out;
}

// "(b) a*_i" → panel "(b)", title "a*_i": the tag is drawn in the panel's corner, not in its title.
std::string split_tag(const std::string& title, std::string* panel) {
  if (title.size() > 3 && title[0] == '(' && title[2] == ')' && title[3] == ' ') {
    *panel = title.substr(0, 3);
    return title.substr(4);
  }
  return title;
}

render::PlotSpec plot(std::string title, std::string ylabel, std::vector<render::Series> series) {
  render::PlotSpec p;
  p.title = split_tag(title, &p.panel);
  const auto starts = [&](const char* w) {
    return std::any_of(series.begin(), series.end(), [w](const render::Series& x) { return x.label.rfind(w, 0) == 0; });
  };
  p.legend_group = starts("edge") ? "edges" : starts("leader") ? "agents" : "followers";
  p.x_label = "t [s]";
  p.y_label = std::move(ylabel);
  p.series = std::move(series);
  return p;
}

render::FrameData frame_at(const Trace& tr, size_t k_end, bool trails, bool edges, bool arrows, const std::string& title) {
  const Scenario& s = tr.scenario;
  const Sample& smp = tr.samples[k_end];
  render::FrameData f;
  f.title = split_tag(title, &f.panel);
  f.radii = {s.radius};
  for (int i = 0; i < s.n; ++i) {
    const AgentData& a = smp.agents[static_cast<size_t>(i)];
    f.positions.push_back(a.p);
    f.roles.push_back(i == s.leader ? render::AgentRole::Leader : render::AgentRole::Follower);
    f.initial_positions.push_back(tr.samples.front().agents[static_cast<size_t>(i)].p);
    if (arrows) {
      f.headings.push_back(a.theta);
      f.gradient_arrows.push_back(i == s.leader ? Vec2(Vec2::Zero()) : a.grad_diff);
    }
  }
  if (trails) {
    const size_t st = std::max<size_t>(1, (k_end + 1) / 600);
    f.trails.resize(static_cast<size_t>(s.n));
    for (size_t k = 0; k <= k_end; k += st)
      for (int i = 0; i < s.n; ++i) f.trails[static_cast<size_t>(i)].push_back(tr.samples[k].agents[static_cast<size_t>(i)].p);
    for (int i = 0; i < s.n; ++i) f.trails[static_cast<size_t>(i)].push_back(smp.agents[static_cast<size_t>(i)].p);
  }
  if (edges)
    for (const Edge& e : smp.graph) f.edges.push_back(render::FrameEdge{e.i, e.j, false});
  f.source = s.field.center;
  f.time = smp.t;
  return f;
}

size_t sample_at(const Trace& tr, double t) {
  size_t best = 0;
  for (size_t k = 0; k < tr.samples.size(); ++k)
    if (std::abs(tr.samples[k].t - t) < std::abs(tr.samples[best].t - t)) best = k;
  return best;
}

render::Renderer& renderer() {
  static std::unique_ptr<render::Renderer> r;
  if (!r) {
    render::RendererDef def = render::DefaultRendererDef();
    def.width = kPanelW;
    def.height = kPanelH;
    r = std::make_unique<render::Renderer>(def);
  }
  return *r;
}

render::Image compose(const std::vector<render::Image>& imgs, int cols) {
  const int rows = (static_cast<int>(imgs.size()) + cols - 1) / cols;
  render::Image out(cols * kPanelW, rows * kPanelH, render::Color{255, 255, 255, 255});
  for (size_t k = 0; k < imgs.size(); ++k) {
    const int ox = static_cast<int>(k) % cols * kPanelW, oy = static_cast<int>(k) / cols * kPanelH;
    const render::Image& im = imgs[k];
    for (int y = 0; y < std::min(im.height, kPanelH); ++y)
      for (int x = 0; x < std::min(im.width, kPanelW); ++x) out.set(ox + x, oy + y, im.at(x, y));
  }
  return out;
}

render::HLine hline(double y, const std::string& label, render::Color c = {110, 110, 110, 255}) {
  render::HLine h;
  h.y = y;
  h.label = label;
  h.color = c;
  return h;
}

}  // namespace

namespace {

// The panels of one figure, in order: frames of the run and plots of its trace.
struct FigurePanels {
  const Trace& tr;
  const Scenario& s;
  render::FrameStyle fs;
  std::vector<render::Scene> scenes;
  int cols = 2;

  explicit FigurePanels(const Trace& t) : tr(t), s(t.scenario), fs(render::DefaultFrameStyle()) {
    fs.gradient_scale = 0.25;
    fs.show_heatmap = false;
    fs.show_contours = false;
    fs.show_time = false;  // the time goes into the panel title (the overlay would overlap it)
  }
  void traj(const std::string& title, bool edges, bool arrows) {
    const size_t last = tr.samples.size() - 1;
    scenes.push_back(render::build_frame_scene(
        frame_at(tr, last, true, edges, arrows, title + ", t = " + num(tr.samples[last].t, 3) + " s"), kPanelW, kPanelH, fs));
  }
  void add_plot(const render::PlotSpec& p) { scenes.push_back(render::build_plot_scene(p, kPanelW, kPanelH)); }
  std::string filter_label() const {
    const std::string label = s.safety.traits().label;
    return label.empty() ? label : " [" + label + "]";
  }
  std::vector<render::HLine> band_lines() const {
    return {hline(s.safety.d_r, "d_r", {200, 0, 0, 255}), hline(s.r, "r", {0, 0, 200, 255})};
  }
  static std::vector<render::HLine> box_lines(double lo, double hi) { return {hline(lo, "bound"), hline(hi, "")}; }
  // (b) a*_i and (c) ω*_i against the input box.
  void command_plots() {
    auto b = plot("(b) a*_i", "a* [m/s²]", agent_series(tr, [](const AgentData& a) { return a.a_cmd; }, false));
    b.hlines = box_lines(s.safety.a_min, s.safety.a_max);
    add_plot(b);
    auto c = plot("(c) ω*_i", "ω* [rad/s]", agent_series(tr, [](const AgentData& a) { return a.omega_cmd; }, false));
    c.hlines = box_lines(s.safety.omega_min, s.safety.omega_max);
    add_plot(c);
  }
  void e_tilde_plot(const std::string& letter) {
    add_plot(plot(letter + " ‖ẽ_i‖", "‖ẽ_i‖ [signal/m]", agent_series(tr, [](const AgentData& a) { return a.e_tilde.norm(); }, true)));
  }
};

void fig3_panels(FigurePanels& P) {
  const Trace& tr = P.tr;
  P.traj("(a) trajectories, orientation-free", true, true);
  auto b = plot("(b) e_io = μ_io − d*", "e_io [signal/m]", agent_series(tr, [](const AgentData& a) { return a.e_io; }, true));
  b.x_range = std::make_pair(0.0, std::min(3.0, tr.samples.back().t));
  b.hlines = {hline(0.0, "")};
  P.add_plot(b);
  P.add_plot(plot("(c) μ_i − μ_io", "μ_i − μ_io [signal/m]",
                  agent_series(tr, [](const AgentData& a) { return a.mu_i - a.mu_io; }, true)));
  render::Series sum;
  sum.label = "Σ_i |μ_i − μ_io|";
  sum.color = render::Color{0, 0, 0, 255};
  for (const Sample& smp : tr.samples) {
    double acc = 0;
    for (int i = 0; i < P.s.n; ++i)
      if (i != P.s.leader) acc += std::abs(smp.agents[static_cast<size_t>(i)].mu_i - smp.agents[static_cast<size_t>(i)].mu_io);
    sum.xs.push_back(smp.t);
    sum.ys.push_back(acc);
  }
  auto d = plot("(d) Σ_i ‖μ_i − μ_io‖", "[signal/m]", {sum});
  d.y_range = std::make_pair(0.0, *std::max_element(sum.ys.begin(), sum.ys.end()) * 1.1);
  P.add_plot(d);
}

void fig5_panels(FigurePanels& P) {
  const Trace& tr = P.tr;
  render::FrameData f0 = frame_at(tr, 0, false, true, true, "(a) initial state and graph G(0)");
  f0.gradient_arrows.clear();  // headings only: the gradient arrows are long at t = 0
  P.scenes.push_back(render::build_frame_scene(f0, kPanelW, kPanelH, P.fs));
  P.traj("(b) trajectories, no safety filter", false, false);
  auto c = plot("(c) μ_ij", "μ_ij [signal/m]", edge_series(tr, [](const EdgeData& e) { return e.mu; }, false));
  c.hlines = {hline(P.s.safety.d_r, "d_r", {200, 0, 0, 255})};
  P.add_plot(c);
  P.e_tilde_plot("(d)");
}

void fig6_panels(FigurePanels& P) {
  const Trace& tr = P.tr;
  P.cols = 4;
  P.traj("(a) trajectories" + P.filter_label(), true, false);
  P.command_plots();
  P.e_tilde_plot("(d)");
  P.add_plot(plot("(e) ‖μ̃_i‖", "‖μ̃_i‖ [signal/m]", agent_series(tr, [](const AgentData& a) { return a.mu_tilde.norm(); }, true)));
  auto f = plot("(f) μ_ij (log scale)", "μ_ij [signal/m]", edge_series(tr, [](const EdgeData& e) { return e.mu; }, false));
  f.hlines = P.band_lines();
  f.log_y = true;
  P.add_plot(f);
  auto g = plot(P.s.safety.traits().reports_gamma ? "(g) γ*_ij (all directed edges, log scale)"
                                                        : "(g) γ*_ij: none (the flockbox filter has no γ)",
                "γ*",
                edge_series(tr, [](const EdgeData& e) { return e.gamma; }, true));
  g.log_y = true;
  g.legend = false;
  P.add_plot(g);
  auto h = plot("(h) h_ij (clipped at 30)", "h_ij", edge_series(tr, [](const EdgeData& e) { return e.h; }, false));
  h.hlines = {hline(0.0, "h = 0", {200, 0, 0, 255})};
  double hmin = 0.0;
  for (const Sample& smp : tr.samples)
    for (const EdgeData& e : smp.directed) hmin = std::min(hmin, e.h);
  h.y_range = std::make_pair(hmin - 0.1 * (30.0 - hmin), 30.0);
  P.add_plot(h);
}

void fig7_panels(FigurePanels& P) {
  const Trace& tr = P.tr;
  render::FrameData f10 = frame_at(tr, sample_at(tr, 10.0), true, true, false, "");
  const render::Rect cam = render::frame_extent(f10, P.fs);
  for (auto [t, letter] : {std::pair{0.0, "(a)"}, std::pair{1.0, "(b)"}, std::pair{10.0, "(c)"}}) {
    const size_t k = sample_at(tr, t);
    render::FrameData f = frame_at(tr, k, k > 0, true, false, std::string(letter) + " graph and trajectories, t = " + num(tr.samples[k].t, 3) + " s");
    f.camera = cam;
    P.scenes.push_back(render::build_frame_scene(f, kPanelW, kPanelH, P.fs));
  }
  auto d = plot("(d) e_io", "e_io [signal/m]", agent_series(tr, [](const AgentData& a) { return a.e_io; }, true));
  d.hlines = {hline(0.0, "")};
  P.add_plot(d);
}

void fig8_panels(FigurePanels& P) {
  const Trace& tr = P.tr;
  P.cols = 3;
  P.traj("(a) trajectories" + P.filter_label(), true, false);
  P.command_plots();
  auto d = plot("(d) h_ij", "h_ij", edge_series(tr, [](const EdgeData& e) { return e.h; }, false));
  d.hlines = {hline(0.0, "h = 0", {200, 0, 0, 255})};
  P.add_plot(d);
  auto e = plot("(e) e_io", "e_io [signal/m]", agent_series(tr, [](const AgentData& a) { return a.e_io; }, true));
  e.hlines = {hline(0.0, "")};
  P.add_plot(e);
  auto f = plot("(f) μ_ij (plotted while the edge exists)", "μ_ij [signal/m]",
                edge_series(tr, [](const EdgeData& x) { return x.mu; }, false));
  f.hlines = P.band_lines();
  P.add_plot(f);
}

}  // namespace

std::vector<std::string> render_figure(const std::string& fig, const Trace& tr, const std::filesystem::path& panel_dir,
                                       const std::filesystem::path& figure_png) {
  const Scenario& s = tr.scenario;
  if (tr.samples.empty()) throw std::invalid_argument("render_figure: empty trace for " + fig);
  FigurePanels P(tr);
  if (fig == "fig3") {
    fig3_panels(P);
  } else if (fig == "fig4") {
    P.traj("(a) trajectories, orientation-based", true, true);
    P.e_tilde_plot("(b)");
  } else if (fig == "fig5") {
    fig5_panels(P);
  } else if (fig == "fig6") {
    fig6_panels(P);
  } else if (fig == "fig7") {
    fig7_panels(P);
  } else if (fig == "fig8") {
    fig8_panels(P);
  } else {
    throw std::invalid_argument("render_figure: unknown figure '" + fig + "' (fig3 … fig8)");
  }
  std::filesystem::create_directories(panel_dir);
  if (figure_png.has_parent_path()) std::filesystem::create_directories(figure_png.parent_path());
  const render::PngMetadata meta{{"scenario", s.name}, {"figure", fig}, {"software", "flockbox reproduce"}};
  std::vector<render::Image> imgs;
  std::vector<std::string> names;
  for (size_t k = 0; k < P.scenes.size(); ++k) {
    imgs.push_back(renderer().render(P.scenes[k]));
    const std::string name = std::string(1, static_cast<char>('a' + k)) + ".png";
    render::write_png((panel_dir / name).string(), imgs.back(), meta);
    names.push_back(name);
  }
  render::write_png(figure_png.string(), compose(imgs, P.cols), meta);
  return names;
}

}  // namespace flockbox::paper
