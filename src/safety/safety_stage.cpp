#include "safety/safety_stage.hpp"

#include <chrono>
#include <stdexcept>

#include "core/parallel_for.hpp"
#include "safety/safety_filter_registry.hpp"

namespace flockbox {

std::string_view to_string(SafetyStatus s) {
  switch (s) {
    case SafetyStatus::kOk: return "ok";
    case SafetyStatus::kFallback: return "fallback";
    case SafetyStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {
constexpr int kFilterGrain = 64;  // agents per thread worth a parallel region (a filter call is 1–10 µs)
}  // namespace

SafetyStage::SafetyStage(const SafetyStageDef& def)
    : name_(def.filter), n_(def.filter_def.agents), dt_(def.filter_def.params.dt), params_(def.filter_def.params) {
  if (n_ < 1) throw std::invalid_argument("SafetyStage: agents=" + std::to_string(n_) + " < 1");
  filter_ = make_safety_filter(def.filter, def.filter_def);
  // The "off" filter has nothing to guard: obstacles are sensed only for filters that use them.
  if (def.obstacles && !filter_->kinematic()) {
    if (!filter_->handles_obstacles())
      throw std::invalid_argument("filter \"" + def.filter + "\" has no obstacle rows (obstacles = true needs a filter that handles them)");
    guard_ = std::make_unique<ObstacleGuard>(def.filter_def.params, def.obstacle);
  }
  parallel_ = !guard_ && filter_->independent_agents();
}

SafetyStage::~SafetyStage() = default;

double SafetyStage::sensing_range() const { return guard_ ? guard_->sensing_range() : 0.0; }

SafetyStatus SafetyStage::update(const SafetyInput& in, SafetyOutput& out) {
  const std::size_t n = static_cast<std::size_t>(n_);
  if (in.selves.size() != n || in.messages.size() != n || in.nominal.size() != n || in.positions.size() != n ||
      (guard_ && in.obstacles.size() != n))
    return SafetyStatus::kInvalidInput;
  const auto t_start = std::chrono::steady_clock::now();
  out.agents.resize(n);
  out.v_next.resize(n);
  out.agent_us.resize(n);
  out.box_violations = 0;
  const bool kinematic = filter_->kinematic();
  const bool bounded = filter_->bounded_inputs();
  flags_.assign(n, 0);
  // Agent i writes only out.*[i], flags_[i] and its own filter memory; the guard (shared counters) is
  // never on this path with more than one thread (parallel_).
  auto one = [&](int ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    AgentSafetyInput a;
    a.agent = ii;
    a.view = LocalView{in.selves[i], in.messages[i]};
    a.v_nom = in.nominal[i].v;
    a.omega_nom = in.nominal[i].omega;
    a.position = in.positions[i];
    a.trace_terms = in.trace_terms;
    if (guard_) {
      a.obstacles = in.obstacles[i];
      a.guard = guard_.get();
      guard_->observe(a.obstacles);
    }
    FilterResult& fr = out.agents[i];
    fr = FilterResult{};
    const auto t0 = std::chrono::steady_clock::now();
    filter_->filter(a, fr);
    const auto t1 = std::chrono::steady_clock::now();
    out.agent_us[i] = static_cast<float>(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const double v = in.selves[i].v;
    out.v_next[i] = kinematic ? a.v_nom : v + fr.a * dt_;
    std::uint8_t f = 0;
    if (fr.nan_input || fr.infeasible) f |= 1;
    if (bounded && (fr.a < params_.a_min - 1e-12 || fr.a > params_.a_max + 1e-12 ||
                    fr.omega < params_.omega_min - 1e-12 || fr.omega > params_.omega_max + 1e-12))
      f |= 2;
    flags_[i] = f;
  };
  parallel_for(n_, parallel_ ? threads_ : 1, kFilterGrain, one);
  SafetyStatus status = SafetyStatus::kOk;
  for (std::uint8_t f : flags_) {
    if (f & 1) status = SafetyStatus::kFallback;
    if (f & 2) ++out.box_violations;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return status;
}

}  // namespace flockbox
