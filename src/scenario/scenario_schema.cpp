#include "scenario/scenario_schema.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "safety/safety_filter_registry.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using R = NumberRule;
using nlohmann::json;

const std::string kMag = format_number(kMaxMagnitude);

// --- structured keys (each validates its whole value) ---

void read_name(JsonReader& r, Scenario& s) {
  s.name = r.string("name", s.name);
  if (!is_safe_name(s.name)) r.fail("name", s.name, kNameRule);
}

// field.H: a symmetric positive definite 2x2 matrix.
void read_field_h(JsonReader& o, FieldSpec& f) {
  const auto* h = o.raw("H");
  if (!h) return;
  if (!h->is_array() || h->size() != 2 || !(*h)[0].is_array() || !(*h)[1].is_array() || (*h)[0].size() != 2 ||
      (*h)[1].size() != 2)
    o.fail("H", *h, "must be a 2x2 array [[h11, h12], [h21, h22]]");
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      if (!(*h)[i][j].is_number()) o.fail("H", *h, "entries must be numbers");
      f.H(i, j) = (*h)[i][j].get<double>();
      if (!(std::abs(f.H(i, j)) <= kMaxMagnitude)) o.fail("H", *h, "entries must have |h| <= " + kMag);
    }
  if (std::abs(f.H(0, 1) - f.H(1, 0)) > 1e-12 * (1 + f.H.norm())) o.fail("H", *h, "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Mat2> es(f.H);
  if (!(es.eigenvalues()(0) > 0))
    o.fail("H", *h, "must be positive definite (eigenvalues " + format_number(es.eigenvalues()(0)) + ", " +
                        format_number(es.eigenvalues()(1)) + "); J = -(p-c)^T H (p-c) must be strongly concave");
}

// field.eigenvalues + field.rotation_deg: H = R diag(λ1, λ2) Rᵀ (instead of H).
void read_field_axes(JsonReader& o, FieldSpec& f) {
  const bool has_h = o.has("H");
  if (has_h && o.has("eigenvalues")) o.fail_rule("field: give either 'H' or 'eigenvalues' (+ 'rotation_deg'), not both");
  if (has_h) return;  // rotation_deg stays unread: with H it is an unknown key
  double l1 = 1, l2 = 1;
  if (const auto* e = o.raw("eigenvalues")) {
    const Vec2 ev = vec2_value(*e, o, "eigenvalues");
    l1 = ev.x();
    l2 = ev.y();
    if (!(l1 > 0 && l2 > 0)) o.fail("eigenvalues", *e, "must both be > 0 (strong concavity)");
    if (!(l1 <= kMaxMagnitude && l2 <= kMaxMagnitude)) o.fail("eigenvalues", *e, "must both be <= " + kMag);
  }
  const double rot = o.number_in("rotation_deg", 0.0, -360.0, 360.0, "deg") * std::numbers::pi / 180.0;
  Eigen::Matrix2d Rm;
  Rm << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot);
  f.H = Rm * Eigen::Vector2d(l1, l2).asDiagonal() * Rm.transpose();
  f.H(0, 1) = f.H(1, 0) = 0.5 * (f.H(0, 1) + f.H(1, 0));
  if (!o.has("eigenvalues")) {  // neither given: H = I; resolved as H alone, so the document reloads
    o.resolved()["H"] = {{f.H(0, 0), f.H(0, 1)}, {f.H(1, 0), f.H(1, 1)}};
    o.resolved().erase("rotation_deg");
  }
}

void read_field_terms(JsonReader& o, FieldSpec& f) {
  const auto* t = o.raw("terms");
  if (!t) {
    json def = json::array();
    for (const auto& term : f.terms) def.push_back({{"w", {term.w.x(), term.w.y()}}, {"s", term.s}});
    o.resolved()["terms"] = def;
    return;
  }
  if (!t->is_array() || t->size() > 64) o.fail("terms", *t, "must be an array of at most 64 {\"w\": [x, y], \"s\": scale}");
  f.terms.clear();
  for (std::size_t k = 0; k < t->size(); ++k) {
    const auto& term = (*t)[k];
    const std::string tk = "terms[" + std::to_string(k) + "]";
    if (!term.is_object() || !term.contains("w") || !term.contains("s") || term.size() != 2)
      o.fail(tk, term, "each term must be exactly {\"w\": [x, y], \"s\": scale}");
    if (!term["s"].is_number()) o.fail(tk + ".s", term["s"], "must be a number");
    FieldSpec::Term tt{vec2_value(term["w"], o, tk + ".w"), term["s"].get<double>()};
    if (!(tt.w.cwiseAbs().maxCoeff() <= kMaxMagnitude)) o.fail(tk + ".w", term["w"], "must have |w| <= " + kMag);
    if (!(tt.s > 0 && tt.s <= kMaxMagnitude)) o.fail(tk + ".s", term["s"], "must be in (0, " + kMag + "]");
    f.terms.push_back(tt);
  }
}

void read_count(JsonReader& o, Scenario& s) {
  if (const auto* c = o.raw("count"); c && !integer_in_range(*c, 2, kMaxAgents))
    o.fail("count", *c, "must be an integer in [2, " + std::to_string(kMaxAgents) +
                            "] (n >= 2: a leader and at least one follower)");
  s.n = static_cast<int>(o.integer("count", s.n, 2, kMaxAgents));
}

void read_leader_index(JsonReader& o, Scenario& s) {
  if (const auto* l = o.raw("leader"); l && !integer_in_range(*l, 0, s.n - 1))
    o.fail("leader", *l, "must be an agent index in [0, " + std::to_string(s.n - 1) + "] (exactly one leader)");
  s.leader = static_cast<int>(o.integer("leader", s.leader, 0, s.n - 1));
}

InitialAgentState initial_state(JsonReader& o, const json& a, std::size_t i, double dt) {
  const std::string ik = "initial[" + std::to_string(i) + "]";
  if (!a.is_array() || a.size() < 3 || a.size() > 4) o.fail(ik, a, "must be [x, y, theta_rad] or [x, y, theta_rad, v]");
  for (const auto& x : a)
    if (!x.is_number() || !std::isfinite(x.get<double>())) o.fail(ik, a, "entries must be finite numbers");
  InitialAgentState st;
  st.p = Vec2(a[0].get<double>(), a[1].get<double>());
  st.theta = a[2].get<double>();
  st.v = a.size() == 4 ? a[3].get<double>() : 0.0;
  check_in_world(o, ik, a, st.p);
  if (!(std::abs(st.theta) <= kMaxAngle)) o.fail(ik, a, "theta must have |theta| <= " + format_number(kMaxAngle) + " rad");
  if (!(std::abs(st.v) * dt <= 0.5 * kBox2dMaxTranslation))
    o.fail(ik, a, "|v|*dt must be <= " + format_number(0.5 * kBox2dMaxTranslation) +
                      " m (half of Box2D's per-step cap b2_maxTranslation = 2 m)");
  return st;
}

void read_initial(JsonReader& o, Scenario& s) {
  const auto* init = o.raw("initial");
  if (init && o.has("random")) o.fail_rule("agents: give either 'initial' or 'random', not both");
  if (!init && !o.has("random"))
    o.fail_rule("agents: give 'initial' (a list of [x, y, theta(, v)]) or 'random' {region, min_gap}");
  if (!init) return;
  if (!init->is_array() || static_cast<int>(init->size()) != s.n)
    o.fail("initial", *init, "must list exactly agents.count = " + std::to_string(s.n) + " states");
  for (std::size_t i = 0; i < init->size(); ++i) s.initial.push_back(initial_state(o, (*init)[i], i, s.dt));
}

// [xmin, ymin, xmax, ymax] inside the world extent, max > min.
void read_box(JsonReader& o, const std::string& key, const json* v, Vec2& lo, Vec2& hi) {
  if (!v || !v->is_array() || v->size() != 4 ||
      !std::all_of(v->begin(), v->end(), [](const json& x) { return x.is_number(); }))
    o.fail(key, v ? *v : json(), "must be [xmin, ymin, xmax, ymax] numbers (m)");
  lo = Vec2((*v)[0].get<double>(), (*v)[1].get<double>());
  hi = Vec2((*v)[2].get<double>(), (*v)[3].get<double>());
  check_in_world(o, key, *v, lo);
  check_in_world(o, key, *v, hi);
  if (!(hi.x() > lo.x() && hi.y() > lo.y())) o.fail(key, *v, "needs xmax > xmin and ymax > ymin");
}

void read_region(JsonReader& o, RandomInitSpec& q) {
  Vec2 lo, hi;
  read_box(o, "region", o.raw("region"), lo, hi);
  q.xmin = lo.x();
  q.ymin = lo.y();
  q.xmax = hi.x();
  q.ymax = hi.y();
}

void read_camera(JsonReader& o, RenderSpec& r) {
  const auto* cam = o.raw("camera");
  if (!cam) return;
  read_box(o, "camera", cam, r.camera_min, r.camera_max);
  r.camera = true;
}

ObstacleDef read_polygon(JsonReader& o) {
  ObstacleDef d{};
  d.kind = ObstacleDef::Kind::kPolygon;
  const auto* v = o.raw("vertices");
  if (!v || !v->is_array() || v->size() < 3 || v->size() > 8)
    o.fail("vertices", v ? *v : json(), "must be 3 to 8 [x, y] points of a convex polygon (Box2D limit 8)");
  for (const auto& p : *v) {
    d.vertices.push_back(vec2_value(p, o, "vertices"));
    check_in_world(o, "vertices", p, d.vertices.back());
  }
  // Convex and counter-clockwise (clockwise input is reversed).
  double area2 = 0;
  const std::size_t m = d.vertices.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2& a = d.vertices[i];
    const Vec2& b = d.vertices[(i + 1) % m];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  if (area2 < 0) std::reverse(d.vertices.begin(), d.vertices.end());
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 e1 = d.vertices[(i + 1) % m] - d.vertices[i];
    const Vec2 e2 = d.vertices[(i + 2) % m] - d.vertices[(i + 1) % m];
    if (e1.x() * e2.y() - e1.y() * e2.x() <= 0) o.fail("vertices", *v, "polygon must be strictly convex");
  }
  Vec2 c = Vec2::Zero();
  for (const auto& p : d.vertices) c += p;
  d.center = c / static_cast<double>(m);
  return d;
}

ObstacleDef read_obstacle(const json& j, JsonReader& parent, std::size_t index) {
  const std::string key = "obstacles[" + std::to_string(index) + "]";
  if (!j.is_object()) parent.fail(key, j, "must be an object");
  JsonReader o(j, parent.key_path(key), parent.file());
  ObstacleDef d = DefaultObstacleDef();
  const std::string type = o.choice("type", "circle", {"circle", "box", "polygon"});
  if (type == "polygon") {
    d = read_polygon(o);
  } else {
    point_key<ObstacleDef>("center", &ObstacleDef::center, "").read(o, d);
    if (type == "circle") {
      d.kind = ObstacleDef::Kind::kCircle;
      d.radius = o.number_required("radius");
      R::length().check(o, "radius", d.radius);
    } else {
      d.kind = ObstacleDef::Kind::kBox;
      if (const auto* h = o.raw("half_extents")) d.half_extents = vec2_value(*h, o, "half_extents");
      else o.resolved()["half_extents"] = {d.half_extents.x(), d.half_extents.y()};
      if (!(d.half_extents.minCoeff() >= kMinLength && d.half_extents.maxCoeff() <= kWorldExtent))
        o.fail("half_extents", {d.half_extents.x(), d.half_extents.y()},
               "must both be in [" + format_number(kMinLength) + ", " + format_number(kWorldExtent) + "] m");
      d.angle = o.number_in("angle_deg", 0.0, -360.0, 360.0, "deg") * std::numbers::pi / 180.0;
    }
  }
  o.finish();
  return d;
}

void read_obstacles(JsonReader& o, Scenario& s) {
  const auto* obs = o.raw("obstacles");
  if (!obs) {
    o.resolved()["obstacles"] = json::array();
    return;
  }
  if (!obs->is_array()) o.fail("obstacles", *obs, "must be an array");
  if (static_cast<long>(obs->size()) > kMaxObstacles)
    o.fail("obstacles", "[" + std::to_string(obs->size()) + " entries]",
           "at most " + std::to_string(kMaxObstacles) + " obstacles (stated input limit)");
  for (std::size_t i = 0; i < obs->size(); ++i) s.obstacles.push_back(read_obstacle((*obs)[i], o, i));
}

template <class Def>
KeyRow<Def> json_key(std::string key, json Def::*m, std::string meaning) {
  KeyDoc doc{key, "object", "", "", "", std::move(meaning), ""};
  return custom_key<Def>(
      doc, [key, m](JsonReader& r, Def& d) {
        if (const auto* v = r.raw(key)) d.*m = *v;
      }, "none");
}

bool log_cosh(const FieldSpec& f) { return f.type == "log_cosh"; }
bool orientation_free(const Scenario& s) { return s.law == FlockingLaw::kOrientationFree; }
bool orientation_based(const Scenario& s) { return s.law == FlockingLaw::kOrientationBased; }

}  // namespace

const KeyTable<Scenario>& root_keys() {
  static const KeyTable<Scenario> t{"", {
      shown_as(custom_key<Scenario>({"name", "string", "", kNameRule, "", "run name; the default run folder is renders/<name>", ""},
                                    read_name, ""),
               [](const Scenario& s) { return short_json(s.name); }),
      string_key<Scenario>("description", &Scenario::description, "free text"),
      seed_key<Scenario>("seed", &Scenario::seed,
                         "seeds the random initial states, clutter, noise and radio; same scenario + seed: bit-identical trace"),
      number_key<Scenario>("dt", &Scenario::dt, R::in(kMinDt, kMaxDt, "s"), "s", "the step; null is an error"),
      integer_key<Scenario>("steps", &Scenario::steps, 1, 100000000, "", "number of steps"),
      integer_key<Scenario>("record_every", &Scenario::record_every, 1, 100000000, "",
                            "trace rows every k steps (the last step is always recorded)"),
      choice_key<Scenario, Scenario::TraceFormat>(
          "trace_format", &Scenario::trace_format,
          {{"csv", Scenario::TraceFormat::kCsv}, {"hdf5", Scenario::TraceFormat::kHdf5}},
          "csv: trace/agents.csv and trace/edges.csv; hdf5: the same tables as datasets of trace/trace.h5 "
          "(chunked, deflate; docs/outputs.md). The trace_hash is the same for both"),
      integer_key<Scenario>("memory_limit_mb", &Scenario::memory_limit_mb, 1, 1L << 30, "MB",
                            "the memory a run may be estimated to need (docs/scenario-schema.md, Memory)"),
  }};
  return t;
}

const KeyTable<FieldSpec>& field_keys() {
  static const KeyTable<FieldSpec> t{"field", {
      choice_key<FieldSpec, std::string>("type", &FieldSpec::type, {{"quadratic", "quadratic"}, {"log_cosh", "log_cosh"}},
                                         "quadratic: J = -(p-c)'H(p-c); log_cosh: minus beta sum s_k log cosh(w_k'(p-c)/s_k)"),
      point_key<FieldSpec>("center", &FieldSpec::center, "the source"),
      shown_as(custom_key<FieldSpec>({"H", "2x2 array", "", "symmetric positive definite", "signal/m^2",
                                      "the field's Hessian is -2H (or give eigenvalues + rotation_deg)", ""},
                                     read_field_h, ""),
               [](const FieldSpec& f) { return short_json({{f.H(0, 0), f.H(0, 1)}, {f.H(1, 0), f.H(1, 1)}}); }),
      custom_key<FieldSpec>({"eigenvalues", "[x, y]", "", "both > 0, <= " + kMag + "; not with H", "signal/m^2",
                             "H's eigenvalues, instead of H", ""},
                            read_field_axes, "none"),
      custom_key<FieldSpec>({"rotation_deg", "number", "", "in [-360, 360]", "deg", "rotation of H's eigenvectors",
                             "field.eigenvalues given"},
                            [](JsonReader&, FieldSpec&) {}, "0"),
      only_when(number_key<FieldSpec>("beta", &FieldSpec::beta, R::in(0.0, kMaxMagnitude), "",
                                      "weight of the log-cosh terms"),
                "field.type = \"log_cosh\"", log_cosh),
      only_when(custom_key<FieldSpec>({"terms", "array", "", "at most 64 {\"w\": [x, y], \"s\": scale > 0}", "",
                                       "the log-cosh terms", ""},
                                      read_field_terms, "two terms"),
                "field.type = \"log_cosh\"", log_cosh),
  }};
  return t;
}

const KeyTable<Scenario>& agents_keys() {
  static const KeyTable<Scenario> t{"agents", {
      shown_as(custom_key<Scenario>({"count", "integer", "", "in [2, " + std::to_string(kMaxAgents) + "]", "",
                                     "n: the leader and n - 1 followers", ""},
                                    read_count, ""),
               [](const Scenario& s) { return short_json(s.n); }),
      shown_as(custom_key<Scenario>({"leader", "integer", "", "an agent index in [0, count - 1]", "", "index of the one leader", ""},
                                    read_leader_index, ""),
               [](const Scenario& s) { return short_json(s.leader); }),
      number_key<Scenario>("radius", &Scenario::radius, R::length(), "m", "body radius"),
      number_key<Scenario>("density", &Scenario::density, R::positive(), "kg/m^2", "mass = density * pi radius^2"),
      custom_key<Scenario>({"initial", "array", "", "exactly count entries [x, y, theta] or [x, y, theta, v]; not with random",
                            "m, rad, m/s", "the initial states", ""},
                           read_initial, "none"),
  }};
  return t;
}

const KeyTable<RandomInitSpec>& random_start_keys() {
  static const KeyTable<RandomInitSpec> t{"agents.random", {
      custom_key<RandomInitSpec>({"region", "array", "", "[xmin, ymin, xmax, ymax], max > min", "m",
                                  "where the connected cluster is grown from the leader", "agents.random given"},
                                 read_region, "required"),
      number_key<RandomInitSpec>("min_gap", &RandomInitSpec::min_gap, R::in(0.0, kWorldExtent, "m"), "m",
                                 "minimum surface gap between bodies"),
      number_key<RandomInitSpec>("max_speed", &RandomInitSpec::max_speed, R::non_negative(), "m/s",
                                 "initial |v| drawn in [0, max_speed]; max_speed*dt <= 1 m"),
      number_key<RandomInitSpec>("upper_clearance", &RandomInitSpec::upper_clearance, R::in(0.0, 0.5, "fraction of r - d_r"), "",
                                 "with a filter: no pair starts with mu in [r - c (r - d_r), r); 0 = no such rule"),
      integer_key<RandomInitSpec>("max_attempts", &RandomInitSpec::max_attempts, 1, kMaxAttempts, "",
                                  "placement attempts before the start is refused"),
  }};
  return t;
}

const KeyTable<Scenario>& leader_keys() {
  static const KeyTable<Scenario> t{"leader", {
      number_key<Scenario>("k_v", &Scenario::k_v, R::positive(), "", "eq:SS speed gain"),
      number_key<Scenario>("k_omega", &Scenario::k_omega, R::positive(), "", "eq:SS turn gain"),
  }};
  return t;
}

const KeyTable<Scenario>& followers_keys() {
  static const KeyTable<Scenario> t{"followers", {
      choice_key<Scenario, FlockingLaw>("law", &Scenario::law,
                                        {{"orientation_based", FlockingLaw::kOrientationBased},
                                         {"orientation_free", FlockingLaw::kOrientationFree}},
                                        "the followers' flocking law"),
      required_number_key<Scenario>("d_star", &Scenario::d_star, R::positive(), "signal/m",
                                    "desired gradient difference d*; rule r > d* > d_r > 0"),
      only_when(number_key<Scenario>("K_f", &Scenario::K_f, R::positive(), "1/s", "orientation-free gain"),
                "followers.law = \"orientation_free\"", orientation_free),
      only_when(number_key<Scenario>("d_o", &Scenario::d_o, R::positive(), "m", "orientation-free offset"),
                "followers.law = \"orientation_free\"", orientation_free),
      only_when(number_key<Scenario>("k_fv", &Scenario::k_fv, R::positive(), "", "orientation-based speed gain"),
                "followers.law = \"orientation_based\"", orientation_based),
      only_when(number_key<Scenario>("k_fomega", &Scenario::k_fomega, R::positive(), "", "orientation-based turn gain"),
                "followers.law = \"orientation_based\"", orientation_based),
      choice_key<Scenario, ImplicitSolverChoice>("implicit_solver", &Scenario::implicit_solver,
                                                 {{"direct", ImplicitSolverChoice::kDirect}, {"jacobi", ImplicitSolverChoice::kJacobi}},
                                                 "filter off: the implicit speeds v = b + C v by sparse LU, or the paper's Jacobi iteration"),
      integer_key<Scenario>("implicit_max_iters", &Scenario::implicit_max_iters, 1, 1000000, "",
                            "Jacobi sweeps (and the fallback on a singular component)"),
      number_key<Scenario>("implicit_tol", &Scenario::implicit_tol, R::above_up_to(0.0, 1.0), "m/s",
                           "the residual max_i |b_i + sum c_ik v_k - v_i| the speeds must meet"),
  }};
  return t;
}

const KeyTable<Scenario>& graph_keys() {
  static const KeyTable<Scenario> t{"graph", {
      choice_key<Scenario, GraphMode>("type", &Scenario::graph, {{"dynamic", GraphMode::kDynamic}, {"complete", GraphMode::kComplete}},
                                      "dynamic: edges while mu_ij < r; complete: the static complete graph"),
      number_key<Scenario>("r", &Scenario::r, R::positive(), "signal/m", "communication range in gradient space"),
      choice_key<Scenario, CommModel>("comm", &Scenario::comm,
                                      {{"gradient", CommModel::kGradient}, {"line_of_sight", CommModel::kLineOfSight}},
                                      "line_of_sight: an edge also needs an unobstructed Box2D ray"),
  }};
  return t;
}

const KeyTable<SafetySpec>& safety_keys() {
  static const KeyTable<SafetySpec> t{"safety", {
      custom_key<SafetySpec>({"filter", "string", "", choices_text(safety_filter_names()), "", "the safety filter (docs/safety.md)", ""},
                             [](JsonReader& r, SafetySpec& q) { q.filter = r.choice("filter", q.filter, safety_filter_names()); },
                             "\"off\""),
      number_key<SafetySpec>("d_r", &SafetySpec::d_r, R::magnitude(), "signal/m",
                             "minimum safe gradient difference; rule r > d* > d_r > 0"),
      number_key<SafetySpec>("epsilon", &SafetySpec::epsilon, R::positive(), "s/m", "ZCBF offset"),
      number_key<SafetySpec>("gamma_ref", &SafetySpec::gamma_ref, R::non_negative(), "", "paper: gamma_ref for every edge"),
      choice_key<SafetySpec, AlphaChoice>("alpha", &SafetySpec::alpha, {{"linear", AlphaChoice::kLinear}, {"cubic", AlphaChoice::kCubic}},
                                          "alpha(h) = gain h or gain h^3"),
      number_key<SafetySpec>("alpha_gain", &SafetySpec::alpha_gain, R::positive(), "", "the gain of alpha"),
      number_key<SafetySpec>("a_min", &SafetySpec::a_min, R::magnitude(), "m/s^2", "admissible acceleration; a_min < 0 < a_max"),
      number_key<SafetySpec>("a_max", &SafetySpec::a_max, R::magnitude(), "m/s^2", "admissible acceleration"),
      number_key<SafetySpec>("omega_min", &SafetySpec::omega_min, R::magnitude(), "rad/s", "admissible turn rate; omega_min < 0 < omega_max"),
      number_key<SafetySpec>("omega_max", &SafetySpec::omega_max, R::magnitude(), "rad/s", "admissible turn rate"),
      number_key<SafetySpec>("gamma_max", &SafetySpec::gamma_max, R::non_negative(), "", "paper: cap on gamma (0 = none, the paper)"),
      bool_key<SafetySpec>("dt_guard", &SafetySpec::dt_guard, "paper: the discrete-time guard (beyond the paper)"),
      choice_key<SafetySpec, QpBackendChoice>("qp", &SafetySpec::qp, {{"fast", QpBackendChoice::kFast}, {"cgal", QpBackendChoice::kCgal}},
                                              "the QP solver; cgal: CGAL's exact solver (slow; for checking)"),
      bool_key<SafetySpec>("require_collision_free", &SafetySpec::require_collision_free,
                           "fail at load unless d_r >= 2 radius A (the radius rule)"),
      bool_key<SafetySpec>("obstacles", &SafetySpec::obstacles, "agent-obstacle safety rows (beyond the paper)"),
      number_key<SafetySpec>("obstacle_margin", &SafetySpec::obstacle_margin, R::magnitude(), "m",
                             "kept surface distance to obstacles (>= 0 with obstacles)"),
      number_key<SafetySpec>("sensing_range", &SafetySpec::sensing_range, R::positive(), "m",
                             "obstacle sensing range (> obstacle_margin with obstacles)"),
  }};
  return t;
}

const KeyTable<LivenessOptions>& liveness_keys() {
  using L = LivenessOptions;
  static const KeyTable<L> t{"safety.liveness", {
      bool_key<L>("band_restoring", &L::band_restoring, "followers' nominal pulls edges back from the band ends"),
      bool_key<L>("leader_pacing", &L::leader_pacing, "the leader's nominal speed waits for its neighbours"),
      bool_key<L>("deadlock_escape", &L::deadlock_escape, "stuck agents perturb their nominal (right-hand turn)"),
      bool_key<L>("flock_spacing", &L::flock_spacing, "followers: pairwise spacing + leader-weighted alignment"),
      bool_key<L>("obstacle_detour", &L::obstacle_detour, "agents near an obstacle turn along its tangent"),
      bool_key<L>("leader_newton", &L::leader_newton, "the leader seeks along -(grad^2 J)^-1 grad J"),
      bool_key<L>("boundary_following", &L::boundary_following, "the leader follows obstacle boundaries out of local minima"),
      bool_key<L>("right_of_way", &L::right_of_way, "followers leave the leader's corridor (measured worse on clutter)"),
      bool_key<L>("trail_following", &L::trail_following, "followers near obstacles head along the leader's relayed breadcrumbs"),
      bool_key<L>("squeeze", &L::squeeze, "flock_spacing near obstacles: the spacing target shrinks toward the lower band"),
      bool_key<L>("routed_pulls", &L::routed_pulls, "band_restoring's pull toward a hidden neighbour goes around the obstacle"),
      bool_key<L>("leader_backtrack", &L::leader_backtrack, "a leader held by a stretched edge backs along its own recent path"),
  }};
  return t;
}

const KeyTable<SafetySpec::Flockbox>& flockbox_keys() {
  using F = SafetySpec::Flockbox;
  static const KeyTable<F> t{"safety.flockbox", {
      auto_number_key<F>("braking", &F::braking, R::positive(), "m/s^2",
                         "braking deceleration b in (0, min(-a_min, a_max)]; auto: min(-a_min, a_max)"),
      auto_number_key<F>("margin", &F::margin, R::positive(), "signal/m", "band margin delta; auto: 1e-3 (r - d_r)"),
      bool_key<F>("steer_search", &F::steer_search, "search the turn rate over [omega_min, omega_max]"),
      bool_key<F>("obstacle_halfplanes", &F::obstacle_halfplanes, "directional obstacle certificates, not the speed cap"),
      bool_key<F>("protect_initial_only", &F::protect_initial_only,
                  "the upper band protects the edges present at t = 0 only (new edges may break)"),
      bool_key<F>("roundoff_allowance", &F::roundoff_allowance, "certificates within 0.1 delta below 0 count as 0"),
  }};
  return t;
}

const KeyTable<SafetySpec::Flockbox::Robust>& robust_keys() {
  using B = SafetySpec::Flockbox::Robust;
  static const KeyTable<B> t{"safety.flockbox.robust", {
      bool_key<B>("enabled", &B::enabled, "robust margins for measured gradients and old or lost messages; false: exact"),
      auto_number_key<B>("noise_bound", &B::noise_bound, R::in(0.0, kMaxMagnitude), "signal/m", "epsilon assumed; auto: sensing.noise_bound"),
      auto_number_key<B>("bias_bound", &B::bias_bound, R::in(0.0, kMaxMagnitude), "signal/m", "beta assumed; auto: sensing.bias_bound"),
      auto_number_key<B>("noise_std", &B::noise_std, R::in(0.0, kMaxMagnitude), "signal/m", "sigma assumed; auto: sensing.noise_std"),
      number_key<B>("gaussian_k", &B::gaussian_k, R::in(0.0, 100.0), "", "Gaussian noise certified at |n| <= k sigma"),
      choice_key<B, B::OutsideRoom>("outside_room", &B::outside_room,
                                    {{"error", B::OutsideRoom::kError}, {"warn", B::OutsideRoom::kWarn}},
                                    "an explicit start with an initial edge outside assumption R5's room: refused, or run "
                                    "uncertified with a warning (truth.certificate)"),
      choice_key<B, B::LowerRows>("lower_rows", &B::lower_rows,
                                  {{"fixed", B::LowerRows::kFixed}, {"bearing", B::LowerRows::kBearing}},
                                  "old or lost messages: the lower band on each agent's own bearing with a cone for its "
                                  "error, or on the fixed half-plane (initial edges) and the agnostic row (later edges)"),
      number_key<B>("reserve_speed", &B::reserve_speed, R::in(0.0, kMaxMagnitude, "m/s"), "m/s",
                    "bearing rows: a move that approaches a neighbour keeps the surplus a pull-away at this speed "
                    "needs, so a stopped pair can always separate; 0: none"),
  }};
  return t;
}

const KeyTable<NavigationOptions>& navigation_keys() {
  using N = NavigationOptions;
  static const KeyTable<N> t{"safety.navigation", {
      number_key<N>("stall_time", &N::stall_time, R::positive(), "s", "boundary_following: stall before following"),
      number_key<N>("progress_distance", &N::progress_distance, R::positive(), "m", "progress step (x |grad J|)"),
      number_key<N>("hit_range", &N::hit_range, R::positive(), "m", "obstacles this close can block the goal direction"),
      number_key<N>("follow_distance", &N::follow_distance, R::positive(), "m", "kept surface distance (< hit_range)"),
      number_key<N>("follow_gain", &N::follow_gain, R::positive(), "1/m", "distance gain"),
      number_key<N>("follow_speed", &N::follow_speed, R::positive(), "m/s", "speed (capped at the flow speed)"),
      number_key<N>("follow_timeout", &N::follow_timeout, R::positive(), "s", "time before turning back (doubles)"),
  }};
  return t;
}

const KeyTable<CorridorOptions>& corridor_keys() {
  using C = CorridorOptions;
  static const KeyTable<C> t{"safety.navigation", {
      number_key<C>("corridor_length", &C::length, R::positive(), "m", "right_of_way: the corridor ahead of the leader"),
      number_key<C>("corridor_width", &C::width, R::positive(), "m", "its half width"),
      number_key<C>("corridor_gain", &C::gain, R::non_negative(), "1/s", "the sidestep gain"),
  }};
  return t;
}

const KeyTable<TrailOptions>& trail_keys() {
  using T = TrailOptions;
  static const KeyTable<T> t{"safety.trail", {
      number_key<T>("crumb_spacing", &T::crumb_spacing, R::positive(), "m", "trail_following: leader travel between breadcrumbs"),
      integer_key<T>("capacity", &T::capacity, 2, Trail::kMaxCrumbs, "", "breadcrumbs kept and relayed (2 doubles each per message)"),
      number_key<T>("lag", &T::lag, R::non_negative(), "m", "trail behind the leader a follower never targets"),
      number_key<T>("range", &T::range, R::positive(), "m", "a sensed obstacle this close (surface) engages the rule"),
      number_key<T>("hold", &T::hold, R::positive(), "s", "the rule stays engaged this long after the last such obstacle"),
      number_key<T>("gain", &T::gain, R::positive(), "1/s", "speed per metre of remaining way (capped at the flow speed)"),
  }};
  return t;
}

const KeyTable<SqueezeOptions>& squeeze_keys() {
  using Q = SqueezeOptions;
  static const KeyTable<Q> t{"safety.squeeze", {
      number_key<Q>("fraction", &Q::fraction, R::above_up_to(0.0, 1.0), "",
                    "squeeze: d* -> d_r + delta + fraction (d* - d_r - delta) near obstacles"),
      number_key<Q>("range", &Q::range, R::positive(), "m", "a sensed obstacle this close (surface) squeezes"),
  }};
  return t;
}

const KeyTable<BacktrackOptions>& backtrack_keys() {
  using K = BacktrackOptions;
  static const KeyTable<K> t{"safety.backtrack", {
      number_key<K>("spacing", &K::spacing, R::positive(), "m", "leader_backtrack: leader travel between kept points of its path"),
      integer_key<K>("capacity", &K::capacity, 2, 256, "", "points of its own path the leader keeps (own memory)"),
      number_key<K>("stretch", &K::stretch, R::in(0.0, 0.5), "", "a kept edge is stretched at mu >= r - delta - stretch (r - d_r)"),
      number_key<K>("release", &K::release, R::in(0.0, 1.0), "", "backing may end once every kept edge has mu <= r - delta - release (r - d_r)"),
      number_key<K>("hold_time", &K::hold_time, R::positive(), "s", "held this long (asking to move, slow, an edge stretched) before backing"),
      number_key<K>("held_speed", &K::held_speed, R::positive(), "m/s", "measured speed at or below it counts as held"),
      number_key<K>("speed", &K::speed, R::positive(), "m/s", "backing speed (capped at the flow speed)"),
      number_key<K>("distance", &K::distance, R::non_negative(), "m", "path retraced at least per episode"),
      number_key<K>("max_time", &K::max_time, R::positive(), "s", "an episode ends after this long"),
      number_key<K>("reach", &K::reach, R::positive(), "m", "a path point this close is passed"),
  }};
  return t;
}

const KeyTable<RoutingOptions>& routing_keys() {
  using O = RoutingOptions;
  static const KeyTable<O> t{"safety.routing", {
      number_key<O>("max_radius", &O::max_radius, R::positive(), "m", "routed_pulls: the farthest waypoint tried"),
      integer_key<O>("rings", &O::rings, 1, 16, "", "waypoint distances tried, evenly up to max_radius"),
      integer_key<O>("directions", &O::directions, 4, 72, "", "waypoint bearings tried"),
      number_key<O>("reach", &O::reach, R::positive(), "m", "a waypoint this close is passed and a new way sought"),
  }};
  return t;
}

const KeyTable<WorldDef>& actuation_world_keys() {
  static const KeyTable<WorldDef> t{"actuation", {
      choice_key<WorldDef, ActuationMode>("mode", &WorldDef::mode, {{"velocity", ActuationMode::kVelocity}, {"force", ActuationMode::kForce}},
                                          "velocity, or force (m a along the heading, torque tracking omega)"),
      number_key<WorldDef>("friction", &WorldDef::friction, R::in(0.0, 1000.0), "", "Box2D Coulomb friction"),
      number_key<WorldDef>("restitution", &WorldDef::restitution, R::in(0.0, 1.0), "", "Box2D restitution"),
      number_key<WorldDef>("torque_gain", &WorldDef::torque_gain, R::positive(), "1/s", "force mode: omega tracking gain"),
  }};
  return t;
}

const KeyTable<Scenario>& actuation_keys() {
  static const KeyTable<Scenario> t{"actuation", {
      number_key<Scenario>("k_a", &Scenario::k_a, R::positive(), "1/s", "a_nom = k_a (v_nom - v)"),
      auto_bool_key<Scenario>("exact_turn_rate", &Scenario::exact_turn_rate,
                              "force mode: the body's angular velocity is set to the commanded omega; auto: with the flockbox filter"),
  }};
  return t;
}

const KeyTable<Scenario>& world_keys() {
  static const KeyTable<Scenario> t{"world", {
      custom_key<Scenario>({"obstacles", "array", "", "at most " + std::to_string(kMaxObstacles) + " circles, boxes, convex polygons",
                            "m", "listed obstacles (docs/obstacles.md)", ""},
                           read_obstacles, "[]"),
      json_key<Scenario>("clutter", &Scenario::clutter_spec, "seeded clutter layers (docs/obstacles.md)"),
      json_key<Scenario>("map", &Scenario::map_spec, "an occupancy map (docs/obstacles.md)"),
  }};
  return t;
}

const KeyTable<ArenaDef>& arena_keys() {
  const auto extent = R::in(-kWorldExtent, kWorldExtent, "m (the world extent)");
  static const KeyTable<ArenaDef> t{"world.arena", {
      required_number_key<ArenaDef>("xmin", &ArenaDef::xmin, extent, "m", "the arena's interior"),
      required_number_key<ArenaDef>("ymin", &ArenaDef::ymin, extent, "m", "the arena's interior"),
      required_number_key<ArenaDef>("xmax", &ArenaDef::xmax, extent, "m", "the arena's interior (> xmin)"),
      required_number_key<ArenaDef>("ymax", &ArenaDef::ymax, extent, "m", "the arena's interior (> ymin)"),
      number_key<ArenaDef>("wall_thickness", &ArenaDef::wall_thickness, R::length(), "m", "the walls' thickness"),
  }};
  return t;
}

const KeyTable<GradientNoiseDef>& sensing_keys() {
  using G = GradientNoiseDef;
  static const KeyTable<G> t{"sensing", {
      number_key<G>("noise_std", &G::noise_std, R::in(0.0, kMaxMagnitude), "signal/m", "sigma: Gaussian noise per component and reading"),
      number_key<G>("noise_bound", &G::noise_bound, R::in(0.0, kMaxMagnitude), "signal/m", "epsilon: uniform in the disk per reading"),
      number_key<G>("bias_bound", &G::bias_bound, R::in(0.0, kMaxMagnitude), "signal/m", "beta: one constant bias per agent"),
      number_key<G>("hessian_noise", &G::hessian_noise, R::in(0.0, 0.99), "", "eta: relative Hessian error"),
      bool_key<G>("gate", &G::gate, "reject readings whose innovation against the own prediction exceeds the gate"),
      auto_number_key<G>("run_risk", &G::run_risk, R::above_up_to(0.0, 0.5), "",
                         "per-run risk of a reading beyond k sigma; sets gaussian_k = sqrt(2 ln(readings/risk)); auto: unset"),
  }};
  return t;
}

const KeyTable<Scenario>& sensing_seed_keys() {
  static const KeyTable<Scenario> t{"sensing", {
      custom_key<Scenario>({"noise_seed", "seed", "", "an integer in [0, 18446744073709551615]", "",
                            "the noise streams' seed; auto: derived from seed", ""},
                           [](JsonReader& r, Scenario& s) {
                             if (r.raw("noise_seed")) s.noise_seed = r.seed("noise_seed", 0);
                           },
                           "auto"),
  }};
  return t;
}

const KeyTable<CommDef>& comm_keys() {
  static const KeyTable<CommDef> t{"comm", {
      integer_key<CommDef>("delay_steps", &CommDef::delay_steps, 0, 1000, "steps", "d: every message is at least d steps old"),
      integer_key<CommDef>("delay_jitter_steps", &CommDef::delay_jitter_steps, 0, 1000, "steps",
                           "J: extra delay uniform in {0..J} per message; the receiver keeps the newest"),
      number_key<CommDef>("loss", &CommDef::loss, R::in(0.0, 0.99), "", "iid probability that a message is lost"),
  }};
  return t;
}

const KeyTable<CommDef>& burst_loss_keys() {
  static const KeyTable<CommDef> t{"comm.burst_loss", {
      number_key<CommDef>("p_gb", &CommDef::p_gb, R::in(0.0, 1.0), "", "Gilbert-Elliott P(good -> bad) per step and link"),
      number_key<CommDef>("p_bg", &CommDef::p_bg, R::in(0.0, 1.0), "", "P(bad -> good); > 0 when p_gb > 0"),
  }};
  return t;
}

const KeyTable<Scenario>& metrics_keys() {
  static const KeyTable<Scenario> t{"metrics", {
      number_key<Scenario>("source_tolerance", &Scenario::source_tolerance, R::positive(), "m", "success radius around the source"),
      number_key<Scenario>("deadlock_speed", &Scenario::deadlock_speed, R::positive(), "m/s", "deadlock: every |v| below it ..."),
      number_key<Scenario>("deadlock_time", &Scenario::deadlock_time, R::positive(), "s", "... for longer than this, away from the source"),
  }};
  return t;
}

const KeyTable<RenderSpec>& render_keys() {
  using V = RenderSpec;
  static const KeyTable<V> t{"render", {
      bool_key<V>("heatmap", &V::heatmap, "the field as a heat map"),
      bool_key<V>("contours", &V::contours, "the field's contour lines"),
      bool_key<V>("gradient_arrows", &V::gradient_arrows, "each agent's measured gradient"),
      number_key<V>("gradient_scale", &V::gradient_scale, R::in(0.0, kMaxMagnitude, "m per unit gradient (0 = auto)"), "m",
                    "arrow length per unit gradient; 0 = auto"),
      integer_key<V>("trail_steps", &V::trail_steps, 0, 100000000, "steps", "recorded steps kept in trails"),
      custom_key<V>({"camera", "array", "", "[xmin, ymin, xmax, ymax], max > min", "m", "the view", ""}, read_camera, "fit"),
  }};
  return t;
}

std::vector<KeyDoc> scenario_key_docs() {
  std::vector<KeyDoc> all;
  auto add = [&all](std::vector<KeyDoc> d) { all.insert(all.end(), d.begin(), d.end()); };
  add(describe(root_keys()));
  add(describe(field_keys()));
  add(describe(agents_keys()));
  add(describe(random_start_keys()));
  add(describe(leader_keys()));
  add(describe(followers_keys()));
  add(describe(graph_keys()));
  add(describe(safety_keys()));
  add(describe(liveness_keys()));
  add(describe(flockbox_keys()));
  add(describe(robust_keys()));
  add(describe(navigation_keys()));
  add(describe(corridor_keys()));
  add(describe(trail_keys()));
  add(describe(squeeze_keys()));
  add(describe(routing_keys()));
  add(describe(backtrack_keys()));
  add(describe(actuation_world_keys()));
  add(describe(actuation_keys()));
  add(describe(world_keys()));
  add(describe(arena_keys()));
  add(describe(sensing_keys()));
  add(describe(sensing_seed_keys()));
  add(describe(comm_keys()));
  add(describe(burst_loss_keys()));
  add(describe(metrics_keys()));
  add(describe(render_keys()));
  for (KeyDoc& d : all) {
    if (d.key.rfind("agents.random.", 0) == 0 && d.applies.empty()) d.applies = "agents.random given";
    if (d.key.rfind("world.arena.", 0) == 0) d.applies = "world.arena given";
  }
  return all;
}

const std::vector<KeyRename>& key_renames() {
  static const std::vector<KeyRename> r{
      {"safety.liveness.exact_turn_rate", "actuation.exact_turn_rate", "it acts on the Box2D bodies, not the filter", "true"},
      {"safety.braking", "safety.flockbox.braking", "a flockbox filter option", "1.5"},
      {"safety.margin", "safety.flockbox.margin", "a flockbox filter option", "0.01"},
      {"safety.liveness.steer_search", "safety.flockbox.steer_search", "a flockbox filter option", "false"},
      {"safety.liveness.obstacle_halfplanes", "safety.flockbox.obstacle_halfplanes", "a flockbox filter option", "false"},
      {"safety.liveness.protect_initial_only", "safety.flockbox.protect_initial_only", "a flockbox filter option", "false"},
      {"safety.liveness.roundoff_allowance", "safety.flockbox.roundoff_allowance", "a flockbox filter option", "false"},
      {"safety.robust", "safety.flockbox.robust", "the flockbox filter's margins", "{\"gaussian_k\": 3}"},
  };
  return r;
}

}  // namespace flockbox
