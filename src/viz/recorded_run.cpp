#include "viz/recorded_run.hpp"

#include <cmath>
#include <stdexcept>

#include "io/csv.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/trace_tables.hpp"

namespace flockbox::viz {

namespace fs = std::filesystem;

struct RecordedStepReader::Files {
  std::unique_ptr<TableRowReader> agents_table, edges_table;
  TableRowReader &agents, &edges;
  int n;
  std::vector<std::string> row;
  std::optional<long> last_step;  // the step read last
  bool edge_pending = false;  // `edge_row` holds an edge row not yet assigned to a step
  std::vector<std::string> edge_row;
  int c_step, c_t, c_agent, c_x, c_y, c_th, c_v, c_a, c_w, c_fe, c_h, c_e, c_muio, c_mui, c_gx, c_gy, c_mx, c_my, c_nn;
  int e_step, e_i, e_j, e_mu, e_d, e_h, e_g, e_act;

  Files(const fs::path& dir, int n_agents)
      : agents_table(open_trace_table(dir, TraceTable::kAgents)),
        edges_table(open_trace_table(dir, TraceTable::kEdges)),
        agents(*agents_table),
        edges(*edges_table),
        n(n_agents) {
    c_step = agents.column("step"), c_t = agents.column("t"), c_agent = agents.column("agent"), c_x = agents.column("x"),
    c_y = agents.column("y"), c_th = agents.column("theta"), c_v = agents.column("v"), c_a = agents.column("a_cmd"),
    c_w = agents.column("omega_cmd"), c_fe = agents.column("flock_err"), c_h = agents.column("min_h"),
    c_e = agents.column("e_io"), c_muio = agents.column("mu_io"), c_mui = agents.column("mu_i"),
    c_gx = agents.column("graddiff_x"), c_gy = agents.column("graddiff_y"), c_mx = agents.column("mutilde_x"),
    c_my = agents.column("mutilde_y"), c_nn = agents.column("n_neighbors");
    e_step = edges.column("step"), e_i = edges.column("i"), e_j = edges.column("j"), e_mu = edges.column("mu_ij"),
    e_d = edges.column("d_ij"), e_h = edges.column("h_ij"), e_g = edges.column("gamma_ij"), e_act = edges.column("active");
  }

  bool next_edge() {
    if (!edge_pending) edge_pending = edges.next(edge_row);
    return edge_pending;
  }
  long edge_step() const { return static_cast<long>(edge_cell(e_step)); }
  // A cell as a number, or an error naming the file, the line and the column.
  static double number(const TableRowReader& r, const std::vector<std::string>& cells, int c) {
    try {
      return to_double(cells[static_cast<size_t>(c)]);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(r.source() + " line " + std::to_string(r.line()) + " column '" +
                               r.header()[static_cast<size_t>(c)] + "': " + e.what());
    }
  }
  double agent_cell(int c) const { return number(agents, row, c); }
  double edge_cell(int c) const { return number(edges, edge_row, c); }
  // Positions, headings and speeds a run can have written: finite and within the input limits.
  double bounded_agent_cell(int c) const {
    const double x = agent_cell(c);
    if (!(std::abs(x) <= kMaxMagnitude))
      throw std::runtime_error(agents.source() + " line " + std::to_string(agents.line()) + " column '" +
                               agents.header()[static_cast<size_t>(c)] + "' = " + row[static_cast<size_t>(c)] +
                               ": not a finite value within +-1e6 (a corrupt trace)");
    return x;
  }
  [[noreturn]] void bad_edge(const std::string& why) const {
    throw std::runtime_error(edges.source() + " line " + std::to_string(edges.line()) + ": " + why);
  }
  [[noreturn]] void edge_not_in_agents() const {
    throw std::runtime_error(edges.source() + ": step " + std::to_string(edge_step()) + " is not in agents.csv");
  }
};

RecordedStepReader::RecordedStepReader(const fs::path& dir) {
  const fs::path scen = dir / "scenario.resolved.json";
  if (!fs::exists(scen)) throw std::runtime_error("'" + dir.string() + "' is not a run folder: no scenario.resolved.json");
  if (!has_trace(dir))
    throw std::runtime_error("'" + dir.string() +
                             "' has no complete trace (trace/agents.csv, trace/edges.csv or trace/trace.h5); rerun with traces");
  scenario_ = load_scenario(read_scenario_json(scen.string()), scen.string());
  files_ = std::make_unique<Files>(dir, scenario_.n);
}

RecordedStepReader::~RecordedStepReader() = default;

bool RecordedStepReader::next(RecordedStep& s) {
  Files& f = *files_;
  const auto cell = [&](int c) { return f.agent_cell(c); };
  const auto bounded = [&](int c) { return f.bounded_agent_cell(c); };
  if (!f.agents.next(f.row)) {
    if (f.next_edge()) f.edge_not_in_agents();  // edge rows after the last step
    return false;
  }
  s = RecordedStep{};
  std::vector<long> neighbours(static_cast<size_t>(f.n), 0);  // (n) n_neighbors of agents.csv, matched by edge rows
  s.step = static_cast<long>(cell(f.c_step));
  s.t = cell(f.c_t);
  if (f.last_step && s.step <= *f.last_step)
    throw std::runtime_error(f.agents.source() + ": step " + std::to_string(s.step) + " after step " +
                             std::to_string(*f.last_step) + " (steps must increase)");
  f.last_step = s.step;
  for (int k = 0; k < f.n; ++k) {
    if (k > 0 && !f.agents.next(f.row))
      throw std::runtime_error(f.agents.source() + ": row count is not a multiple of n = " + std::to_string(f.n));
    if (static_cast<int>(cell(f.c_agent)) != k || static_cast<long>(cell(f.c_step)) != s.step)
      throw std::runtime_error(f.agents.source() + ": agents out of order at step " + std::to_string(s.step));
    s.p.emplace_back(bounded(f.c_x), bounded(f.c_y));
    s.theta.push_back(bounded(f.c_th));
    s.v.push_back(bounded(f.c_v));
    neighbours[static_cast<size_t>(k)] = static_cast<long>(cell(f.c_nn));
    s.a_cmd.push_back(cell(f.c_a));
    s.omega_cmd.push_back(cell(f.c_w));
    s.flock_err.push_back(cell(f.c_fe));
    s.min_h.push_back(cell(f.c_h));
    s.e_io.push_back(cell(f.c_e));
    s.mu_io.push_back(cell(f.c_muio));
    s.mu_i.push_back(cell(f.c_mui));
    s.grad_diff.emplace_back(cell(f.c_gx), cell(f.c_gy));
    s.mu_tilde.emplace_back(cell(f.c_mx), cell(f.c_my));
  }
  // This step's edges; an edge row of an earlier step was of a step that agents.csv does not have.
  while (f.next_edge()) {
    const long step = f.edge_step();
    if (step < s.step) f.edge_not_in_agents();
    if (step > s.step) break;
    const auto& e = f.edge_row;
    const auto ec = [&](int c) { return f.edge_cell(c); };
    const double i = ec(f.e_i), j = ec(f.e_j);
    if (!(i >= 0 && i < f.n && j >= 0 && j < f.n && i != j && i == std::floor(i) && j == std::floor(j)))
      f.bad_edge("edge (" + e[static_cast<size_t>(f.e_i)] + ", " + e[static_cast<size_t>(f.e_j)] +
                 ") needs two different agents in [0, " + std::to_string(f.n - 1) + "]");
    if (--neighbours[static_cast<size_t>(i)] < 0)
      f.bad_edge("agent " + e[static_cast<size_t>(f.e_i)] + " has more edge rows at step " + std::to_string(s.step) +
                 " than its n_neighbors in agents.csv");
    s.edges.push_back({static_cast<int>(i), static_cast<int>(j), ec(f.e_mu), ec(f.e_d), ec(f.e_h), ec(f.e_g),
                       e[static_cast<size_t>(f.e_act)] == "1"});
    f.edge_pending = false;
  }
  for (int k = 0; k < f.n; ++k)
    if (neighbours[static_cast<size_t>(k)] != 0)
      throw std::runtime_error(f.edges.source() + ": agent " + std::to_string(k) + " has " +
                               std::to_string(neighbours[static_cast<size_t>(k)]) + " fewer edge rows at step " +
                               std::to_string(s.step) + " than its n_neighbors in agents.csv (a row missing?)");
  return true;
}

RecordedExtent read_recorded_extent(const fs::path& dir) {
  const std::unique_ptr<TableRowReader> table = open_trace_table(dir, TraceTable::kAgents);
  TableRowReader& agents = *table;
  const auto c_step = static_cast<size_t>(agents.column("step")), c_x = static_cast<size_t>(agents.column("x")),
             c_y = static_cast<size_t>(agents.column("y"));
  RecordedExtent ext;
  std::vector<std::string> row;
  while (agents.next(row)) {
    const Vec2 p(to_double(row[c_x]), to_double(row[c_y]));
    ext.box = ext.box ? std::pair{ext.box->first.cwiseMin(p), ext.box->second.cwiseMax(p)} : std::pair{p, p};
    ext.last_step = static_cast<long>(to_double(row[c_step]));
  }
  return ext;
}

RecordedExtent check_recorded_trace(const fs::path& dir) {
  RecordedStepReader reader(dir);
  RecordedExtent ext;
  RecordedStep st;
  while (reader.next(st)) {
    for (const Vec2& p : st.p)
      ext.box = ext.box ? std::pair{ext.box->first.cwiseMin(p), ext.box->second.cwiseMax(p)} : std::pair{p, p};
    ext.last_step = st.step;
  }
  return ext;
}

RecordedRun load_recorded_run(const fs::path& dir) {
  RecordedStepReader reader(dir);
  RecordedRun run;
  run.dir = dir;
  run.scenario = reader.scenario();
  RecordedStep s;
  while (reader.next(s)) run.steps.push_back(std::move(s));
  return run;
}

}  // namespace flockbox::viz
