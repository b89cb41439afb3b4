#include "viz/recorded_run.hpp"

#include <stdexcept>

#include "io/csv.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox::viz {

RecordedRun load_recorded_run(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  RecordedRun run;
  run.dir = dir;
  const fs::path scen = dir / "scenario.resolved.json";
  if (!fs::exists(scen)) throw std::runtime_error("'" + dir.string() + "' is not a run folder: no scenario.resolved.json");
  const fs::path agents_csv = dir / "trace" / "agents.csv";
  const fs::path edges_csv = dir / "trace" / "edges.csv";
  if (!fs::exists(agents_csv) || !fs::exists(edges_csv))
    throw std::runtime_error("'" + dir.string() + "' has no complete trace (trace/agents.csv, trace/edges.csv); rerun with traces");
  run.scenario = load_scenario(read_scenario_json(scen.string()), scen.string());
  const int n = run.scenario.n;

  const CsvTable a = read_csv(agents_csv.string());
  const int c_step = a.column("step"), c_t = a.column("t"), c_agent = a.column("agent"), c_x = a.column("x"),
            c_y = a.column("y"), c_th = a.column("theta"), c_v = a.column("v"), c_a = a.column("a_cmd"),
            c_w = a.column("omega_cmd"), c_fe = a.column("flock_err"), c_h = a.column("min_h"),
            c_e = a.column("e_io"), c_muio = a.column("mu_io"), c_mui = a.column("mu_i"),
            c_gx = a.column("graddiff_x"), c_gy = a.column("graddiff_y"), c_mx = a.column("mutilde_x"),
            c_my = a.column("mutilde_y");
  if (a.rows.size() % static_cast<size_t>(n) != 0)
    throw std::runtime_error(agents_csv.string() + ": row count is not a multiple of n = " + std::to_string(n));
  for (size_t r = 0; r < a.rows.size(); r += static_cast<size_t>(n)) {
    RecordedStep s;
    s.step = static_cast<long>(to_double(a.rows[r][c_step]));
    s.t = to_double(a.rows[r][c_t]);
    for (int k = 0; k < n; ++k) {
      const auto& row = a.rows[r + static_cast<size_t>(k)];
      if (static_cast<int>(to_double(row[c_agent])) != k)
        throw std::runtime_error(agents_csv.string() + ": agents out of order at step " + std::to_string(s.step));
      s.p.emplace_back(to_double(row[c_x]), to_double(row[c_y]));
      s.theta.push_back(to_double(row[c_th]));
      s.v.push_back(to_double(row[c_v]));
      s.a_cmd.push_back(to_double(row[c_a]));
      s.omega_cmd.push_back(to_double(row[c_w]));
      s.flock_err.push_back(to_double(row[c_fe]));
      s.min_h.push_back(to_double(row[c_h]));
      s.e_io.push_back(to_double(row[c_e]));
      s.mu_io.push_back(to_double(row[c_muio]));
      s.mu_i.push_back(to_double(row[c_mui]));
      s.grad_diff.emplace_back(to_double(row[c_gx]), to_double(row[c_gy]));
      s.mu_tilde.emplace_back(to_double(row[c_mx]), to_double(row[c_my]));
    }
    run.steps.push_back(std::move(s));
  }

  const CsvTable e = read_csv(edges_csv.string());
  const int e_step = e.column("step"), e_i = e.column("i"), e_j = e.column("j"), e_mu = e.column("mu_ij"),
            e_d = e.column("d_ij"), e_h = e.column("h_ij"), e_g = e.column("gamma_ij"), e_act = e.column("active");
  size_t k = 0;
  for (const auto& row : e.rows) {
    const long step = static_cast<long>(to_double(row[e_step]));
    while (k < run.steps.size() && run.steps[k].step < step) ++k;
    if (k == run.steps.size() || run.steps[k].step != step)
      throw std::runtime_error(edges_csv.string() + ": step " + std::to_string(step) + " is not in agents.csv");
    run.steps[k].edges.push_back({static_cast<int>(to_double(row[e_i])), static_cast<int>(to_double(row[e_j])),
                                  to_double(row[e_mu]), to_double(row[e_d]), to_double(row[e_h]), to_double(row[e_g]),
                                  row[e_act] == "1"});
  }
  return run;
}

}  // namespace flockbox::viz
