#include "python/sim_handle.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>

#include "field/signal_field.hpp"
#include "io/atomic_file.hpp"
#include "io/staged_folder.hpp"
#include "render/renderer.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/run.hpp"
#include "scenario/reachability.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/reference_run.hpp"
#include "sim/summary.hpp"
#include "sim/trace_recorder.hpp"
#include "viz/frame_maker.hpp"
#include "world/world.hpp"

namespace flockbox::python {

SimHandle::SimHandle(const Scenario& scenario, std::optional<std::filesystem::path> trace_dir, bool trails)
    : sim_(std::make_unique<Simulation>(scenario)), trails_(trails) {
  if (trace_dir) {  // a run folder, as run_scenario() writes it: summary.json comes last, in finish_trace()
    const std::filesystem::path out = normalized_folder(*trace_dir);
    (void)recover_run_folder(out);
    check_run_folder_replaceable(out);
    staged_ = std::make_unique<StagedFolder>(out);
    run_dir_ = staged_->path();
    write_file_atomic(run_dir_ / "scenario.resolved.json", scenario.json.dump(2) + "\n");
    rec_ = std::make_unique<TraceRecorder>(run_dir_, scenario.leader, scenario.trace_format);
  }
  if (trails_) {
    viz::FrameOptions fo;
    viz::read_render_options(sim_->scenario(), fo);
    maker_ = std::make_unique<viz::FrameMaker>(sim_->scenario(), fo);
  }
}

SimHandle::~SimHandle() {
  if (!rec_) return;
  try {  // garbage collection, reset() or close(): the rows so far become a finished run folder
    (void)finish_trace();
  } catch (...) {  // a destructor must not throw; the staging folder is removed with staged_
  }
}

void SimHandle::step(long k, std::span<const double> nominal, const Simulation::NominalOverride& controller) {
  if (!nominal.empty() && nominal.size() != 2 * static_cast<size_t>(n()))
    throw std::invalid_argument("nominal: " + std::to_string(nominal.size()) + " values, need n x 2 = " +
                                std::to_string(2 * n()));
  if (!nominal.empty()) {
    sim_->set_nominal_override([nominal](const SimData&, std::span<double> vw) {
      std::copy(nominal.begin(), nominal.end(), vw.begin());
    });
  } else {
    sim_->set_nominal_override(controller);
  }
  struct Restore {  // the override lasts for this call only, also when a step throws
    Simulation& s;
    ~Restore() { s.set_nominal_override({}); }
  } restore{*sim_};
  const Scenario& s = sim_->scenario();
  const auto t0 = std::chrono::steady_clock::now();
  for (long q = 0; q < k; ++q) {
    sim_->step();
    const SimData& d = sim_->data();
    // The same rows as run_scenario(): every record_every steps and the last one.
    if (rec_ && (d.step % s.record_every == 0 || sim_->done())) {
      rec_->record(d);
      last_recorded_ = d.step;
    }
    for (const AgentData& a : d.agents) max_slack_ = std::max(max_slack_, a.qp_slack);
    if (maker_) {
      viz::RecordedStep p;
      p.p.reserve(d.agents.size());
      for (const auto& a : d.agents) p.p.push_back(a.p);
      maker_->push(p);
    }
  }
  wall_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rec_ && sim_->done()) (void)finish_trace();  // the horizon: the run folder is complete
}

int SimHandle::edge_count() const { return static_cast<int>(sim_->data().directed.size()); }

void SimHandle::positions(double* out) const {
  for (int i = 0; i < n(); ++i) {
    const Vec2 p = sim_->world().agent(i).position;
    out[2 * i] = p.x();
    out[2 * i + 1] = p.y();
  }
}
void SimHandle::headings(double* out) const {
  for (int i = 0; i < n(); ++i) out[i] = sim_->world().agent(i).theta;
}
void SimHandle::speeds(double* out) const {
  for (int i = 0; i < n(); ++i) out[i] = sim_->world().agent(i).v;
}
void SimHandle::gradients(double* out) const {
  for (int i = 0; i < n(); ++i) {
    const Vec2 g = sim_->field().gradient(sim_->world().agent(i).position);
    out[2 * i] = g.x();
    out[2 * i + 1] = g.y();
  }
}
void SimHandle::nominal_commands(double* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) {
    out[2 * i] = a[i].v_nom;
    out[2 * i + 1] = a[i].omega_nom;
  }
}
void SimHandle::nominal_accel(double* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) out[i] = a[i].a_nom;
}
void SimHandle::filtered_commands(double* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) {
    out[2 * i] = a[i].a_cmd;
    out[2 * i + 1] = a[i].omega_cmd;
  }
}
void SimHandle::filter_status(std::int32_t* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) out[i] = a[i].qp_status;
}
void SimHandle::filter_active(std::int32_t* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) out[i] = a[i].qp_active;
}
void SimHandle::filter_slack(double* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) out[i] = a[i].qp_slack;
}
void SimHandle::certificate(bool* out) const {
  const auto& a = sim_->data().agents;
  for (int i = 0; i < n(); ++i) out[i] = a[i].certificate;
}
// Both below walk the messages in the order the filter stage built `directed` from them (i, then i's list).
void SimHandle::true_mu(double* out) const {
  const auto& a = sim_->data().agents;
  size_t k = 0;
  for (int i = 0; i < n(); ++i)
    for (const NeighborMessage& m : sim_->messages()[static_cast<size_t>(i)])
      out[k++] = (sim_->field().gradient(a[static_cast<size_t>(m.id)].p) - sim_->field().gradient(a[static_cast<size_t>(i)].p)).norm();
}
void SimHandle::message_ages(std::int32_t* out) const {
  size_t k = 0;
  for (int i = 0; i < n(); ++i)
    for (const NeighborMessage& m : sim_->messages()[static_cast<size_t>(i)])
      out[k++] = m.age == NeighborMessage::kNever ? -1 : m.age;
}
void SimHandle::edges(std::int32_t* ij, double* mu, double* h) const {
  const auto& d = sim_->data().directed;
  for (size_t k = 0; k < d.size(); ++k) {
    ij[2 * k] = d[k].i;
    ij[2 * k + 1] = d[k].j;
    mu[k] = d[k].mu;
    h[k] = d[k].h;
  }
}

nlohmann::json SimHandle::summary() {
  sim_->mutable_stats().wall_seconds = wall_seconds_;  // this session's stepping time
  const Scenario& s = sim_->scenario();
  // The stages that depend on the scenario only run once, however often the summary is asked for.
  if (!reference_) reference_ = Reference{source_reachability(s), leader_alone_time_to_source(s)};
  RunSummary j = make_summary(*sim_, judge_mission(*sim_, reference_->leader_alone_time, reference_->reach),
                              scenario_warnings(s, &reference_->reach));
  j.trace_hash = trace_hash_;
  return to_json(j);
}

std::string SimHandle::finish_trace() {
  if (!rec_) {
    if (trace_hash_.empty()) throw std::runtime_error("finish_trace: this Simulation has no trace_dir");
    return trace_hash_;  // finished already (at the horizon, or by an earlier call)
  }
  if (sim_->steps_done() > 0 && last_recorded_ != sim_->data().step) rec_->record(sim_->data());
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(rec_->finish()));
  rec_.reset();
  trace_hash_ = hex;
  write_file_atomic(run_dir_ / "summary.json", summary().dump(2) + "\n");
  staged_->commit();
  run_dir_ = staged_->final_path();
  return trace_hash_;
}

render::Image SimHandle::render(int width, int height, const std::string& title) {
  const viz::RecordedStep step = sim_->steps_done() > 0 ? viz::step_of(sim_->data()) : initial_step();
  if (!maker_) {  // no trails kept: a frame without them
    viz::FrameOptions fo;
    viz::read_render_options(sim_->scenario(), fo);
    viz::FrameMaker maker(sim_->scenario(), fo);
    return maker.image(step, cached_renderer(width, height), title, width, height);
  }
  return maker_->image(step, cached_renderer(width, height), title, width, height);
}

// t = 0: the bodies where they start, every per-agent series 0 and no edges (the graph is built in the first step).
viz::RecordedStep SimHandle::initial_step() const {
  viz::RecordedStep st;
  const auto count = static_cast<size_t>(n());
  for (auto* v : {&st.theta, &st.v, &st.a_cmd, &st.omega_cmd, &st.flock_err, &st.min_h, &st.e_io, &st.mu_io, &st.mu_i})
    v->assign(count, 0.0);
  st.grad_diff.assign(count, Vec2::Zero());
  st.mu_tilde.assign(count, Vec2::Zero());
  for (int i = 0; i < n(); ++i) {
    st.p.push_back(sim_->world().agent(i).position);
    st.theta[static_cast<size_t>(i)] = sim_->world().agent(i).theta;
    st.v[static_cast<size_t>(i)] = sim_->world().agent(i).v;
  }
  return st;
}

render::Renderer& cached_renderer(int width, int height) {
  static std::mutex mu;
  static std::map<std::pair<int, int>, std::unique_ptr<render::Renderer>> cache;
  std::lock_guard lock(mu);
  auto& r = cache[{width, height}];
  if (!r) {
    render::RendererDef rd = render::DefaultRendererDef();
    rd.width = width;
    rd.height = height;
    if (const char* font = std::getenv("FLOCKBOX_FONT")) rd.font_path = font;  // as the CLI
    r = std::make_unique<render::Renderer>(rd);
  }
  return *r;
}

}  // namespace flockbox::python
