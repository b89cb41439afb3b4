#include "scenario/cross_key_rules.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "field/reading_gate.hpp"
#include "scenario/certificate_room.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/key_table.hpp"

namespace flockbox {

void check_band_rule(const Scenario& s, JsonReader& root) {
  const SafetySpec& q = s.safety;
  if (!(q.d_r > 0)) root.fail("safety.d_r", q.d_r, "rule r > d* > d_r > 0 broken: d_r must be > 0");
  if (s.graph == GraphMode::kDynamic || q.traits().filters) {
    if (!(s.r > s.d_star))
      root.fail("graph.r", s.r,
                "rule r > d* > d_r > 0 broken: r = " + format_number(s.r) + " <= d* = " + format_number(s.d_star));
    if (!(s.d_star > q.d_r))
      root.fail("safety.d_r", q.d_r,
                "rule r > d* > d_r > 0 broken: d_r = " + format_number(q.d_r) + " >= d* = " + format_number(s.d_star));
  }
  if (q.traits().filters && s.graph == GraphMode::kComplete)
    root.fail("safety.filter", q.filter, "the CBF filter needs graph.type = \"dynamic\" (edges exist while mu < r)");
}

void check_input_box(const Scenario& s, JsonReader& root) {
  const SafetySpec& q = s.safety;
  if (!(q.a_min < 0 && q.a_max > 0)) root.fail("safety.a_min", q.a_min, "need a_min < 0 < a_max (braking must be admissible)");
  if (!(q.omega_min < 0 && q.omega_max > 0)) root.fail("safety.omega_min", q.omega_min, "need omega_min < 0 < omega_max");
  const double most = std::min(-q.a_min, q.a_max);
  if (q.flockbox.braking && *q.flockbox.braking > most)
    root.fail("safety.flockbox.braking", *q.flockbox.braking, "must be in (0, min(-a_min, a_max)] = (0, " + format_number(most) + "]");
}

void check_obstacle_rows(const Scenario& s, JsonReader& root) {
  const SafetySpec& q = s.safety;
  if (!q.obstacles) return;
  if (!(q.obstacle_margin >= 0.0)) root.fail("safety.obstacle_margin", q.obstacle_margin, "must be >= 0");
  if (!(q.sensing_range > q.obstacle_margin))
    root.fail("safety.sensing_range", q.sensing_range,
              "must be > safety.obstacle_margin (the obstacle cap needs sensing_range - obstacle_margin > 0)");
}

void check_navigation(const Scenario& s, JsonReader& root) {
  try {
    validate(s.safety.liveness.navigation);
  } catch (const std::invalid_argument& e) {
    root.fail_rule(e.what());
  }
}

void check_backtrack(const Scenario& s, JsonReader& root) {
  const BacktrackOptions& k = s.safety.liveness.backtrack;
  if (!(k.stretch > 0.0 && k.stretch < 0.5)) root.fail("safety.backtrack.stretch", k.stretch, "must be in (0, 0.5)");
  if (!(k.release >= k.stretch && k.release < 1.0))
    root.fail("safety.backtrack.release", k.release, "must be in [safety.backtrack.stretch, 1)");
}

void check_start_arena_radio(const Scenario& s, JsonReader& root) {
  const RandomInitSpec& q = s.random_init;
  if (q.enabled && !(q.max_speed * s.dt <= 0.5 * kBox2dMaxTranslation))
    root.fail("agents.random.max_speed", q.max_speed,
              "max_speed*dt must be <= " + format_number(0.5 * kBox2dMaxTranslation) + " m (half of Box2D's per-step cap)");
  const ArenaDef& a = s.arena;
  if (a.enabled && !(a.xmax > a.xmin && a.ymax > a.ymin))
    root.fail("world.arena.xmax", a.xmax, "arena needs xmax > xmin and ymax > ymin");
  if (s.radio.p_gb > 0.0 && !(s.radio.p_bg > 0.0))
    root.fail("comm.burst_loss.p_bg", s.radio.p_bg, "must be > 0 when p_gb > 0 (a link would stay lost for ever)");
  // The same cap as comm.loss for what the radio loses in all: iid loss and the bursts' stationary loss.
  const double burst = s.radio.p_gb > 0.0 ? s.radio.p_gb / (s.radio.p_gb + s.radio.p_bg) : 0.0;
  const double lost = 1.0 - (1.0 - s.radio.loss) * (1.0 - burst);
  if (lost > 0.99)
    root.fail("comm.burst_loss.p_gb", s.radio.p_gb,
              "the radio would lose " + format_number(lost) + " of all messages (mean burst loss p_gb/(p_gb + p_bg) = " +
                  format_number(burst) + ", comm.loss = " + format_number(s.radio.loss) + "); at most 0.99");
}

void check_robust_room(const Scenario& s, JsonReader& root) {
  const CertificateRoom room = certificate_room(s);
  if (!room.certified) return;
  const double left = s.r - s.safety.d_r - 2.0 * room.delta - 6.0 * room.E;
  if (left > 0.0) return;
  // Name the key that contributes most to E, as the user spelled it (the filter's own bound, else the model's).
  const SafetySpec::Flockbox::Robust& b = s.safety.flockbox.robust;
  const GradientNoiseDef n = assumed_noise(s);
  struct Part {
    const char* name;
    bool assumed;
    double value, share;
  };
  const Part parts[] = {{"noise_bound", b.noise_bound.has_value(), n.noise_bound, n.noise_bound},
                        {"bias_bound", b.bias_bound.has_value(), n.bias_bound, n.bias_bound},
                        {"noise_std", b.noise_std.has_value(), n.noise_std, b.gaussian_k * n.noise_std}};
  const Part& top = *std::max_element(std::begin(parts), std::end(parts),
                                      [](const Part& a, const Part& c) { return a.share < c.share; });
  root.fail(std::string(top.assumed ? "safety.flockbox.robust." : "sensing.") + top.name, top.value,
            "the robust margins leave no room in the band: r - d_r - 2 delta - 6E = " + format_number(s.r) + " - " +
                format_number(s.safety.d_r) + " - 2*" + format_number(room.delta) + " - 6*" + format_number(room.E) +
                " = " + format_number(left) + " <= 0 (E = eps + beta + k sigma); lower the noise bounds or widen the "
                "band (graph.r, safety.d_r)");
}

void check_radius_rule(const Scenario& s, JsonReader& root) {
  if (!s.safety.require_collision_free) return;
  const double A = make_field(s.field)->curvature_upper();
  const double need = 2.0 * s.radius * A;
  if (s.safety.d_r < need)
    root.fail("safety.d_r", s.safety.d_r,
              "require_collision_free needs the radius rule d_r >= 2*radius*A = " + format_number(need) + " (radius " +
                  format_number(s.radius) + " m, A = " + format_number(A) + ")");
}

void check_gate(const Scenario& s, JsonReader& root) {
  if (s.sensing.gate && !(assumed_noise(s).noise_std > 0.0))
    root.fail("sensing.gate", true,
              "needs Gaussian noise: sensing.noise_std (or safety.flockbox.robust.noise_std) > 0 (the gate's reference "
              "is certified in sigma)");
}

void resolve_run_risk(Scenario& s, const nlohmann::json& doc, JsonReader& root) {
  if (!s.sensing.run_risk) return;
  const double risk = *s.sensing.run_risk;
  // The readings the truth block counts: the centre, and the offset point of the orientation-free law.
  const double per_step = s.law == FlockingLaw::kOrientationFree ? 2.0 : 1.0;
  const double readings = per_step * static_cast<double>(s.n) * static_cast<double>(s.steps);
  double k = 0.0;
  try {
    k = GaussianTail::k_for_run(readings, risk);
  } catch (const std::invalid_argument& e) {
    root.fail("sensing.run_risk", risk, e.what());
  }
  const nlohmann::json* given = nullptr;
  if (doc.contains("safety") && doc["safety"].is_object() && doc["safety"].contains("flockbox") &&
      doc["safety"]["flockbox"].is_object() && doc["safety"]["flockbox"].contains("robust") &&
      doc["safety"]["flockbox"]["robust"].is_object() && doc["safety"]["flockbox"]["robust"].contains("gaussian_k"))
    given = &doc["safety"]["flockbox"]["robust"]["gaussian_k"];
  // A resolved document carries the derived k: the same value reloads; any other is a contradiction.
  if (given && !(std::abs(s.safety.flockbox.robust.gaussian_k - k) <= 1e-12 * k))
    root.fail("safety.flockbox.robust.gaussian_k", *given,
              "contradicts sensing.run_risk = " + format_number(risk) + ", which sets k = sqrt(2 ln(" +
                  format_number(readings) + " readings / risk)) = " + format_number(k) + "; give one of the two");
  s.safety.flockbox.robust.gaussian_k = k;
  root.resolved()["safety"]["flockbox"]["robust"]["gaussian_k"] = k;
}

void check_cross_key_rules(const Scenario& s, JsonReader& root) {
  check_gate(s, root);
  check_band_rule(s, root);
  check_input_box(s, root);
  check_obstacle_rows(s, root);
  check_navigation(s, root);
  check_backtrack(s, root);
  check_start_arena_radio(s, root);
  check_robust_room(s, root);
  check_radius_rule(s, root);
}

}  // namespace flockbox
