#pragma once
// The constant model of one experiment (MuJoCo's mjModel): everything a run needs, validated at
// load (scenario_loader.hpp). The mutable state lives in sim/simulation.hpp.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/leader_law.hpp"
#include "control/leader_navigation.hpp"
#include "control/liveness_nominal.hpp"
#include "control/orientation_based_law.hpp"
#include "control/orientation_free_law.hpp"
#include "core/comm_def.hpp"
#include "core/math_types.hpp"
#include "field/gradient_sensor.hpp"
#include "safety/filter_types.hpp"
#include "safety/safety_filter_registry.hpp"
#include "safety/obstacle_guard.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

enum class FlockingLaw { kOrientationFree, kOrientationBased };
enum class GraphMode { kDynamic, kComplete };
enum class AlphaChoice { kLinear, kCubic };
enum class QpBackendChoice { kFast, kCgal };
enum class CommModel { kGradient, kLineOfSight };
/// Filter off, how the followers' implicit speeds are solved: sparse LU per component to implicit_tol
/// (default), or the paper's distributed Jacobi iteration capped at implicit_max_iters (reference).
enum class ImplicitSolverChoice { kDirect, kJacobi };

/// J = −(p−c)ᵀH(p−c) (type "quadratic") or the log-cosh bowl (type "log_cosh").
struct FieldSpec {
  std::string type = "quadratic";
  Mat2 H = Mat2::Identity();  ///< SPD (1/m² · signal)
  Vec2 center = Vec2::Zero(); ///< source position (m)
  double beta = 0.5;          ///< log_cosh only: weight of the log-cosh terms
  struct Term {
    Vec2 w;
    double s;
  };
  std::vector<Term> terms = {{Vec2(1.0, 0.0), 1.0}, {Vec2(0.6, 0.8), 2.0}};  ///< log_cosh only
};

struct InitialAgentState {
  Vec2 p = Vec2::Zero();  ///< m
  double theta = 0.0;     ///< rad
  double v = 0.0;         ///< m/s
};

/// Random initial states: a connected cluster grown from the leader inside `region`.
struct RandomInitSpec {
  bool enabled = false;
  double xmin = -5, ymin = -5, xmax = 5, ymax = 5;  ///< m
  double min_gap = 0.1;                            ///< minimum surface gap between bodies (m)
  double max_speed = 0.0;                          ///< initial |v| drawn in [0, max_speed] (m/s)
  /// With a filter: no pair starts with μ in [r − c (r − d_r), r), c = upper_clearance (the flockbox filter assumes
  /// every initial edge has room δ below r; families draw with 0.02). 0 = no such rule.
  double upper_clearance = 0.0;
  int max_attempts = 200000;
};

struct SafetySpec {
  std::string filter = "off"; ///< a registered safety filter name (safety_filter_names())
  /// What the chosen filter is (safety_filters.def): callers ask this, never the name.
  const SafetyFilterTraits& traits() const { return safety_filter_traits(filter); }
  double d_r = DefaultSafetyParamsDef().d_r;            ///< minimum safe gradient difference (signal/m)
  double epsilon = DefaultSafetyParamsDef().epsilon;    ///< ZCBF offset ε (s/m)
  double gamma_ref = DefaultSafetyParamsDef().gamma_ref;  ///< γ_ref for every edge
  AlphaChoice alpha = AlphaChoice::kLinear;
  double alpha_gain = DefaultSafetyParamsDef().alpha_gain;  ///< α(h) = gain·h or gain·h³
  double a_min = DefaultSafetyParamsDef().a_min, a_max = DefaultSafetyParamsDef().a_max;  ///< m/s²
  double omega_min = DefaultSafetyParamsDef().omega_min, omega_max = DefaultSafetyParamsDef().omega_max;  ///< rad/s
  double gamma_max = DefaultSafetyParamsDef().gamma_max;  ///< 0 = no cap (the paper)
  bool dt_guard = DefaultSafetyParamsDef().dt_guard;   ///< discrete-time guard (beyond the paper)
  QpBackendChoice qp = QpBackendChoice::kFast;
  bool require_collision_free = false;  ///< fail at load when the radius rule does not hold
  bool obstacles = false;    ///< add agent–obstacle ZCBF rows (beyond the paper)
  double obstacle_margin = DefaultObstacleGuardDef().margin;       ///< m
  double sensing_range = DefaultObstacleGuardDef().sensing_range;  ///< m, obstacle sensing range
  /// "safety.liveness": flockbox mode's nominal additions (docs/safety.md §Liveness), their switches and the
  /// parameters of boundary_following ("safety.navigation") and right_of_way's corridor; ignored by other filters.
  LivenessOptions liveness = DefaultLivenessOptionsDef();
  /// "safety.flockbox": the flockbox filter's own options (docs/safety.md); ignored by the other filters.
  struct Flockbox {
    std::optional<double> braking;  ///< braking deceleration b (m/s²); auto: min(−a_min, a_max)
    std::optional<double> margin;   ///< band margin δ (signal/m); auto: default_band_margin(r, d_r)
    bool steer_search = true;       ///< search the turn rate over [ω_min, ω_max]
    bool obstacle_halfplanes = true;  ///< directional obstacle certificates instead of the speed cap
    bool protect_initial_only = true;  ///< the upper band protects the edges present at t = 0 only (new edges may break)
    bool roundoff_allowance = true;  ///< certificates within 0.1 δ below 0 count as 0 (float32 positions)
    /// "safety.flockbox.robust": margins for measured gradients and old or lost messages (docs/safety.md
    /// §Robust margins); an absent bound is the declared model's (sensing.*).
    struct Robust {
      bool enabled = true;        ///< false: the exact filter whatever the models (flockbox, exact margins)
      std::optional<double> noise_bound;  ///< ε assumed (signal/m); auto: sensing.noise_bound
      std::optional<double> bias_bound;   ///< β assumed (signal/m); auto: sensing.bias_bound
      std::optional<double> noise_std;    ///< σ assumed (signal/m); auto: sensing.noise_std
      double gaussian_k = 4.0;    ///< Gaussian noise certified at ‖n‖ ≤ kσ
      /// An explicit start with an initial edge outside assumption R5's room (scenario/certificate_room.hpp):
      /// an error at load, or a warning and a run whose truth.certificate says it is not certified.
      enum class OutsideRoom { kError, kWarn } outside_room = OutsideRoom::kError;
      /// Old or lost messages: the lower band of every edge on the bearing row (SafetyParams::bearing_lower), or
      /// of initial edges on the half-plane fixed at the first call and of later edges on the agnostic row.
      enum class LowerRows { kFixed, kBearing } lower_rows = LowerRows::kBearing;
      /// Bearing rows: an approaching move keeps the reserve 2L·c(v_r) of this speed (m/s) for pulling away.
      double reserve_speed = DefaultSafetyParamsDef().bearing_reserve_speed;
    } robust;
  } flockbox;
};

/// "render": how frames look. Read by viz; validated at load with every other section.
struct RenderSpec {
  bool heatmap = true;
  bool contours = true;
  bool gradient_arrows = true;
  double gradient_scale = 0.0;     ///< m per unit gradient; 0 = auto (longest arrow ≈ 8 % of the view)
  int trail_steps = 100000;        ///< recorded steps kept in trails
  bool camera = false;             ///< false = fit the view
  Vec2 camera_min = Vec2::Zero();  ///< m
  Vec2 camera_max = Vec2::Zero();  ///< m
};

/// What one obstacle generator (a "world.clutter" layer or a "world.map") achieved. Typed, so the
/// loader's warnings never read its own output document back.
struct ObstacleReport {
  std::string key;           ///< "world.clutter[1]"
  std::size_t obstacles = 0;
  bool met = true;           ///< false: the target was not reached (a warning, not an error)
  std::string message;       ///< one line
};

struct Scenario {
  std::string name = "scenario";  ///< names the run folder (renders/<name>)
  std::string description;
  std::string source_file;   ///< where it was loaded from (messages)
  nlohmann::json json;       ///< the validated document with defaults filled in (recorded in the run folder)

  std::uint64_t seed = 1;
  double dt = DefaultSafetyParamsDef().dt;  ///< s
  long steps = 2000;
  int record_every = 1;      ///< trace rows every k steps (the last step is always recorded)
  /// The trace's file format: trace/agents.csv + trace/edges.csv, or trace/trace.h5 (docs/outputs.md).
  enum class TraceFormat { kCsv, kHdf5 } trace_format = TraceFormat::kCsv;
  long memory_limit_mb = 4096;  ///< a run estimated to need more is refused at load (scenario/memory_estimate.hpp)

  FieldSpec field;

  int n = 5;
  int leader = 0;
  double radius = 0.05;      ///< m
  double density = 1.0;      ///< kg/m²
  std::vector<InitialAgentState> initial;  ///< (n) listed, or generated from random_init and the seed
  RandomInitSpec random_init;

  FlockingLaw law = FlockingLaw::kOrientationBased;
  double k_v = DefaultLeaderGains().k_v, k_omega = DefaultLeaderGains().k_omega;  ///< leader, eq:SS
  double d_star = DefaultOrientationBasedGains().d_star;  ///< d* (signal/m); required in a scenario (the paper: 2)
  double K_f = DefaultOrientationFreeGains().K_f, d_o = DefaultOrientationFreeGains().d_o;  ///< orientation-free law
  double k_fv = DefaultOrientationBasedGains().k_fv, k_fomega = DefaultOrientationBasedGains().k_fomega;  ///< orientation-based law
  ImplicitSolverChoice implicit_solver = ImplicitSolverChoice::kDirect;
  int implicit_max_iters = 100;  ///< Jacobi sweeps (solver "jacobi"; the fallback on a singular component)
  double implicit_tol = 1e-12;   ///< m/s, max_i |b_i + Σ c_ik v_k − v_i| required of the solved speeds

  GraphMode graph = GraphMode::kDynamic;
  double r = DefaultSafetyParamsDef().r;  ///< communication range in gradient space (signal/m)
  CommModel comm = CommModel::kGradient;

  SafetySpec safety;

  /// "actuation": the Box2D world's mode and contact parameters (mode, friction, restitution, torque_gain).
  WorldDef world = DefaultWorldDef();
  double k_a = DefaultSafetyParamsDef().k_a;  ///< a_nom = k_a (v_nom − v) (1/s)
  /// Force mode: set the body's angular velocity to the commanded ω; auto: on with the flockbox filter.
  std::optional<bool> exact_turn_rate;

  ArenaDef arena;
  std::vector<ObstacleDef> obstacles;
  nlohmann::json clutter_spec;  ///< world.clutter as given (the generator's document, docs/obstacles.md); null: none
  nlohmann::json map_spec;      ///< world.map as given (an occupancy map, docs/obstacles.md); null: none
  std::vector<ObstacleReport> obstacle_reports;  ///< one per clutter layer and map

  RenderSpec render;

  /// "sensing": gradient noise models, beyond the paper. sensing.seed is noise_seed, else derived from `seed`.
  GradientNoiseDef sensing = DefaultGradientNoiseDef();
  std::optional<std::uint64_t> noise_seed;  ///< sensing.noise_seed as given; auto: derived from `seed`
  /// "comm": the radio (delay, jitter, loss, bursts), beyond the paper (radio.seed derived from `seed`).
  CommDef radio = DefaultCommDef();

  /// Set at load when the start breaks the robust certificate's room R5 and outside_room = "warn" (one line).
  std::string certificate_start;

  /// Old spellings met at load (one line each, printed as warnings; docs/scenario-schema.md §Deprecated).
  std::vector<std::string> deprecations;

  double source_tolerance = 0.1;  ///< m
  double deadlock_speed = 1e-3;   ///< m/s
  double deadlock_time = 5.0;     ///< s
};

}  // namespace flockbox
