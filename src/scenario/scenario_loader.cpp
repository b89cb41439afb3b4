#include "scenario/scenario_loader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/random.hpp"
#include "io/atomic_file.hpp"
#include "safety/safety_filter_registry.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/initial_conditions.hpp"
#include "scenario/input_limits.hpp"
#include "scenario/reachability.hpp"
#include "scenario/memory_estimate.hpp"
#include "scenario/json_input.hpp"
#include "scenario/json_reader.hpp"

namespace flockbox {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

Vec2 vec2_of(const nlohmann::json& v, JsonReader& r, const std::string& key) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    r.fail(key, v, "must be [x, y] numbers");
  const Vec2 out(v[0].get<double>(), v[1].get<double>());
  if (!out.allFinite() || out.cwiseAbs().maxCoeff() > kFloat32Max)
    r.fail(key, v, "must be finite, within Box2D's float32 range |x| <= 3.4e38");
  return out;
}

Vec2 read_vec2(JsonReader& r, const std::string& key, const Vec2& def) {
  const auto* v = r.raw(key);
  if (!v) {
    r.resolved()[key] = {def.x(), def.y()};
    return def;
  }
  return vec2_of(*v, r, key);
}

// Gains, ranges and tolerances: > 0 and no larger than the stated input limit.
void positive(JsonReader& r, const std::string& key, double x) {
  if (!(x > 0)) r.fail(key, x, "must be > 0");
  if (!(x <= kMaxMagnitude)) r.fail(key, x, "must be <= " + fmt(kMaxMagnitude) + " (stated input limit)");
}

// The stated limits (scenario/input_limits.hpp), named in the message so a user can look them up.
void within_extent(JsonReader& r, const std::string& key, const nlohmann::json& value, const Vec2& p) {
  if (!(p.cwiseAbs().maxCoeff() <= kWorldExtent))
    r.fail(key, value, "must lie in the world extent |x|, |y| <= " + fmt(kWorldExtent) + " m (Box2D float32 precision)");
}
Vec2 read_point(JsonReader& r, const std::string& key, const Vec2& def) {
  const Vec2 p = read_vec2(r, key, def);
  within_extent(r, key, r.resolved()[key], p);
  return p;
}
void magnitude(JsonReader& r, const std::string& key, double x, double limit = kMaxMagnitude) {
  if (!(std::abs(x) <= limit)) r.fail(key, x, "must have |value| <= " + fmt(limit) + " (stated input limit)");
}
void length(JsonReader& r, const std::string& key, double x) {
  if (!(x > 0)) r.fail(key, x, "must be > 0");
  if (!(x >= kMinLength && x <= kWorldExtent))
    r.fail(key, x, "must be in [" + fmt(kMinLength) + ", " + fmt(kWorldExtent) + "] m");
}

FieldSpec read_field(JsonReader& root) {
  FieldSpec f;
  auto o = root.object("field");
  if (!o) {
    root.resolved()["field"] = {{"type", "quadratic"}, {"H", {{1, 0}, {0, 1}}}, {"center", {0, 0}}};
    return f;
  }
  f.type = o->choice("type", "quadratic", {"quadratic", "log_cosh"});
  f.center = read_point(*o, "center", Vec2::Zero());
  const bool has_h = o->has("H");
  const bool has_axes = o->has("eigenvalues");
  if (has_h && has_axes) o->fail_rule("field: give either 'H' or 'eigenvalues' (+ 'rotation_deg'), not both");
  if (has_h) {
    const auto* h = o->raw("H");
    if (!h->is_array() || h->size() != 2 || !(*h)[0].is_array() || !(*h)[1].is_array() || (*h)[0].size() != 2 ||
        (*h)[1].size() != 2)
      o->fail("H", *h, "must be a 2x2 array [[h11, h12], [h21, h22]]");
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        if (!(*h)[i][j].is_number()) o->fail("H", *h, "entries must be numbers");
        f.H(i, j) = (*h)[i][j].get<double>();
        if (!(std::abs(f.H(i, j)) <= kMaxMagnitude)) o->fail("H", *h, "entries must have |h| <= " + fmt(kMaxMagnitude));
      }
    if (std::abs(f.H(0, 1) - f.H(1, 0)) > 1e-12 * (1 + f.H.norm())) o->fail("H", *h, "must be symmetric");
    Eigen::SelfAdjointEigenSolver<Mat2> es(f.H);
    if (!(es.eigenvalues()(0) > 0))
      o->fail("H", *h, "must be positive definite (eigenvalues " + fmt(es.eigenvalues()(0)) + ", " +
                           fmt(es.eigenvalues()(1)) + "); J = -(p-c)^T H (p-c) must be strongly concave");
  } else {
    o->raw("H");
    double l1 = 1, l2 = 1;
    if (const auto* e = o->raw("eigenvalues")) {
      const Vec2 ev = vec2_of(*e, *o, "eigenvalues");
      l1 = ev.x();
      l2 = ev.y();
      if (!(l1 > 0 && l2 > 0)) o->fail("eigenvalues", *e, "must both be > 0 (strong concavity)");
      if (!(l1 <= kMaxMagnitude && l2 <= kMaxMagnitude)) o->fail("eigenvalues", *e, "must both be <= " + fmt(kMaxMagnitude));
    }
    const double rot = o->number_in("rotation_deg", 0.0, -360.0, 360.0, "deg") * std::numbers::pi / 180.0;
    Eigen::Matrix2d R;
    R << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot);
    f.H = R * Eigen::Vector2d(l1, l2).asDiagonal() * R.transpose();
    f.H(0, 1) = f.H(1, 0) = 0.5 * (f.H(0, 1) + f.H(1, 0));
  }
  if (f.type == "log_cosh") {
    f.beta = o->number_in("beta", 0.5, 0.0, kMaxMagnitude);
    if (const auto* t = o->raw("terms")) {
      if (!t->is_array() || t->size() > 64) o->fail("terms", *t, "must be an array of at most 64 {\"w\": [x, y], \"s\": scale}");
      for (std::size_t k = 0; k < t->size(); ++k) {
        const auto& term = (*t)[k];
        const std::string tk = "terms[" + std::to_string(k) + "]";
        if (!term.is_object() || !term.contains("w") || !term.contains("s") || term.size() != 2)
          o->fail(tk, term, "each term must be exactly {\"w\": [x, y], \"s\": scale}");
        if (!term["s"].is_number()) o->fail(tk + ".s", term["s"], "must be a number");
        FieldSpec::Term tt{vec2_of(term["w"], *o, tk + ".w"), term["s"].get<double>()};
        if (!(tt.w.cwiseAbs().maxCoeff() <= kMaxMagnitude)) o->fail(tk + ".w", term["w"], "must have |w| <= " + fmt(kMaxMagnitude));
        if (!(tt.s > 0 && tt.s <= kMaxMagnitude)) o->fail(tk + ".s", term["s"], "must be in (0, " + fmt(kMaxMagnitude) + "]");
        f.terms.push_back(tt);
      }
    } else {
      f.terms = {{Vec2(1, 0), 1.0}, {Vec2(0.6, 0.8), 2.0}};
    }
  } else {
    o->raw("beta");
    o->raw("terms");
    if (o->has("beta") || o->has("terms")) o->fail_rule("field: 'beta' and 'terms' apply to type \"log_cosh\" only");
  }
  if (!has_axes) o->resolved()["H"] = {{f.H(0, 0), f.H(0, 1)}, {f.H(1, 0), f.H(1, 1)}};
  o->finish();
  root.resolved()["field"] = o->resolved();
  return f;
}

// "render": validated here with every other section (a typo fails at load, not after the trace).
RenderSpec read_render(JsonReader& o, JsonReader& root) {
  RenderSpec r;
  r.heatmap = o.boolean("heatmap", r.heatmap);
  r.contours = o.boolean("contours", r.contours);
  r.gradient_arrows = o.boolean("gradient_arrows", r.gradient_arrows);
  r.gradient_scale = o.number_in("gradient_scale", r.gradient_scale, 0.0, kMaxMagnitude, "m per unit gradient (0 = auto)");
  r.trail_steps = static_cast<int>(o.integer("trail_steps", r.trail_steps, 0, 100000000));
  if (const auto* cam = o.raw("camera")) {
    if (!cam->is_array() || cam->size() != 4 ||
        !std::all_of(cam->begin(), cam->end(), [](const nlohmann::json& x) { return x.is_number(); }))
      o.fail("camera", *cam, "must be [xmin, ymin, xmax, ymax] numbers (m)");
    r.camera_min = Vec2((*cam)[0].get<double>(), (*cam)[1].get<double>());
    r.camera_max = Vec2((*cam)[2].get<double>(), (*cam)[3].get<double>());
    within_extent(o, "camera", *cam, r.camera_min);
    within_extent(o, "camera", *cam, r.camera_max);
    if (!(r.camera_max.x() > r.camera_min.x() && r.camera_max.y() > r.camera_min.y()))
      o.fail("camera", *cam, "needs xmax > xmin and ymax > ymin");
    r.camera = true;
  }
  o.finish();
  root.resolved()["render"] = o.resolved();
  return r;
}

ObstacleDef read_obstacle(const nlohmann::json& j, JsonReader& parent, size_t index) {
  const std::string key = "obstacles[" + std::to_string(index) + "]";
  if (!j.is_object()) parent.fail(key, j, "must be an object");
  JsonReader o(j, parent.key_path(key), parent.file());
  ObstacleDef d{};
  const std::string type = o.choice("type", "circle", {"circle", "box", "polygon"});
  if (type == "circle") {
    d.kind = ObstacleDef::Kind::kCircle;
    d.center = read_point(o, "center", Vec2::Zero());
    d.radius = o.number_required("radius");
    length(o, "radius", d.radius);
  } else if (type == "box") {
    d.kind = ObstacleDef::Kind::kBox;
    d.center = read_point(o, "center", Vec2::Zero());
    d.half_extents = read_vec2(o, "half_extents", Vec2(0.5, 0.5));
    if (!(d.half_extents.minCoeff() >= kMinLength && d.half_extents.maxCoeff() <= kWorldExtent))
      o.fail("half_extents", {d.half_extents.x(), d.half_extents.y()},
             "must both be in [" + fmt(kMinLength) + ", " + fmt(kWorldExtent) + "] m");
    d.angle = o.number_in("angle_deg", 0.0, -360.0, 360.0, "deg") * std::numbers::pi / 180.0;
  } else {
    d.kind = ObstacleDef::Kind::kPolygon;
    const auto* v = o.raw("vertices");
    if (!v || !v->is_array() || v->size() < 3 || v->size() > 8)
      o.fail("vertices", v ? *v : nlohmann::json(), "must be 3 to 8 [x, y] points of a convex polygon (Box2D limit 8)");
    for (const auto& p : *v) {
      d.vertices.push_back(vec2_of(p, o, "vertices"));
      within_extent(o, "vertices", p, d.vertices.back());
    }
    // Convex and counter-clockwise (clockwise input is reversed).
    double area2 = 0;
    const size_t m = d.vertices.size();
    for (size_t i = 0; i < m; ++i) {
      const Vec2& a = d.vertices[i];
      const Vec2& b = d.vertices[(i + 1) % m];
      area2 += a.x() * b.y() - b.x() * a.y();
    }
    if (area2 < 0) std::reverse(d.vertices.begin(), d.vertices.end());
    for (size_t i = 0; i < m; ++i) {
      const Vec2 e1 = d.vertices[(i + 1) % m] - d.vertices[i];
      const Vec2 e2 = d.vertices[(i + 2) % m] - d.vertices[(i + 1) % m];
      if (e1.x() * e2.y() - e1.y() * e2.x() <= 0) o.fail("vertices", *v, "polygon must be strictly convex");
    }
    Vec2 c = Vec2::Zero();
    for (const auto& p : d.vertices) c += p;
    d.center = c / static_cast<double>(m);
  }
  o.finish();
  return d;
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

Scenario load_scenario(const nlohmann::json& doc, const std::string& source) {
  Scenario s;
  s.source_file = source;
  JsonReader root(doc, "", source);
  s.name = root.string("name", "scenario");
  if (!is_safe_name(s.name)) root.fail("name", s.name, kNameRule);
  s.description = root.string("description", "");
  s.seed = root.seed("seed", 1);
  s.dt = root.number("dt", 0.01);
  if (!(s.dt >= kMinDt && s.dt <= kMaxDt)) root.fail("dt", s.dt, "must be in [1e-06, 0.1] s");
  s.steps = root.integer("steps", 2000, 1, 100000000);
  s.record_every = static_cast<int>(root.integer("record_every", 1, 1, 100000000));
  const long memory_limit_mb = root.integer("memory_limit_mb", kDefaultMemoryLimitMb, 1, 1L << 30);

  s.field = read_field(root);

  // --- agents ---
  {
    auto o = root.object("agents");
    if (!o) root.fail_rule("key 'agents' is required");
    if (const auto* c = o->raw("count"); c && !integer_in_range(*c, 2, kMaxAgents))
      o->fail("count", *c, "must be an integer in [2, " + std::to_string(kMaxAgents) +
                               "] (n >= 2: a leader and at least one follower)");
    s.n = static_cast<int>(o->integer("count", 5, 2, kMaxAgents));
    if (const auto* l = o->raw("leader"); l && !integer_in_range(*l, 0, s.n - 1))
      o->fail("leader", *l, "must be an agent index in [0, " + std::to_string(s.n - 1) + "] (exactly one leader)");
    s.leader = static_cast<int>(o->integer("leader", 0, 0, s.n - 1));
    s.radius = o->number("radius", 0.05);
    length(*o, "radius", s.radius);
    s.density = o->number("density", 1.0);
    positive(*o, "density", s.density);
    magnitude(*o, "density", s.density);
    const auto* init = o->raw("initial");
    auto rnd = o->object("random");
    if (init && rnd) o->fail_rule("agents: give either 'initial' or 'random', not both");
    if (!init && !rnd) o->fail_rule("agents: give 'initial' (a list of [x, y, theta(, v)]) or 'random' {region, min_gap}");
    if (init) {
      if (!init->is_array() || static_cast<int>(init->size()) != s.n)
        o->fail("initial", *init, "must list exactly agents.count = " + std::to_string(s.n) + " states");
      for (size_t i = 0; i < init->size(); ++i) {
        const auto& a = (*init)[i];
        if (!a.is_array() || a.size() < 3 || a.size() > 4)
          o->fail("initial[" + std::to_string(i) + "]", a, "must be [x, y, theta_rad] or [x, y, theta_rad, v]");
        InitialAgentState st;
        const std::string ik = "initial[" + std::to_string(i) + "]";
        for (const auto& x : a)
          if (!x.is_number() || !std::isfinite(x.get<double>()))
            o->fail(ik, a, "entries must be finite numbers");
        st.p = Vec2(a[0].get<double>(), a[1].get<double>());
        st.theta = a[2].get<double>();
        st.v = a.size() == 4 ? a[3].get<double>() : 0.0;
        within_extent(*o, ik, a, st.p);
        if (!(std::abs(st.theta) <= kMaxAngle)) o->fail(ik, a, "theta must have |theta| <= " + fmt(kMaxAngle) + " rad");
        if (!(std::abs(st.v) * s.dt <= 0.5 * kBox2dMaxTranslation))
          o->fail(ik, a, "|v|*dt must be <= " + fmt(0.5 * kBox2dMaxTranslation) +
                             " m (half of Box2D's per-step cap b2_maxTranslation = 2 m)");
        s.initial.push_back(st);
      }
    } else {
      s.random_init.enabled = true;
      const auto* reg = rnd->raw("region");
      if (!reg || !reg->is_array() || reg->size() != 4 ||
          !std::all_of(reg->begin(), reg->end(), [](const nlohmann::json& x) { return x.is_number(); }))
        rnd->fail("region", reg ? *reg : nlohmann::json(), "must be [xmin, ymin, xmax, ymax] numbers (m)");
      s.random_init.xmin = (*reg)[0].get<double>();
      s.random_init.ymin = (*reg)[1].get<double>();
      s.random_init.xmax = (*reg)[2].get<double>();
      s.random_init.ymax = (*reg)[3].get<double>();
      within_extent(*rnd, "region", *reg, Vec2(s.random_init.xmin, s.random_init.ymin));
      within_extent(*rnd, "region", *reg, Vec2(s.random_init.xmax, s.random_init.ymax));
      if (!(s.random_init.xmax > s.random_init.xmin && s.random_init.ymax > s.random_init.ymin))
        rnd->fail("region", *reg, "needs xmax > xmin and ymax > ymin");
      s.random_init.min_gap = rnd->number_in("min_gap", 0.1, 0.0, kWorldExtent, "m");
      s.random_init.max_speed = rnd->number("max_speed", 0.0);
      s.random_init.upper_clearance = rnd->number_in("upper_clearance", 0.0, 0.0, 0.5, "fraction of r - d_r");
      if (s.random_init.max_speed < 0) rnd->fail("max_speed", s.random_init.max_speed, "must be >= 0");
      if (!(s.random_init.max_speed * s.dt <= 0.5 * kBox2dMaxTranslation))
        rnd->fail("max_speed", s.random_init.max_speed,
                  "max_speed*dt must be <= " + fmt(0.5 * kBox2dMaxTranslation) + " m (half of Box2D's per-step cap)");
      s.random_init.max_attempts = static_cast<int>(rnd->integer("max_attempts", 200000, 1, kMaxAttempts));
      rnd->finish();
      o->resolved()["random"] = rnd->resolved();
    }
    o->finish();
    root.resolved()["agents"] = o->resolved();
  }

  // --- leader and followers ---
  {
    auto o = root.object("leader");
    if (o) {
      s.k_v = o->number("k_v", s.k_v);
      s.k_omega = o->number("k_omega", s.k_omega);
      positive(*o, "k_v", s.k_v);
      positive(*o, "k_omega", s.k_omega);
      o->finish();
      root.resolved()["leader"] = o->resolved();
    }
  }
  {
    auto o = root.object("followers");
    if (!o) root.fail_rule("key 'followers' is required (law, d_star and gains)");
    const std::string law = o->choice("law", "orientation_based", {"orientation_free", "orientation_based"});
    s.law = law == "orientation_free" ? FlockingLaw::kOrientationFree : FlockingLaw::kOrientationBased;
    s.d_star = o->number_required("d_star");
    positive(*o, "d_star", s.d_star);
    if (s.law == FlockingLaw::kOrientationFree) {
      s.K_f = o->number("K_f", s.K_f);
      s.d_o = o->number("d_o", s.d_o);
      positive(*o, "K_f", s.K_f);
      positive(*o, "d_o", s.d_o);
      if (o->has("k_fv") || o->has("k_fomega")) o->fail_rule("followers: k_fv/k_fomega belong to law \"orientation_based\"");
    } else {
      s.k_fv = o->number("k_fv", s.k_fv);
      s.k_fomega = o->number("k_fomega", s.k_fomega);
      positive(*o, "k_fv", s.k_fv);
      positive(*o, "k_fomega", s.k_fomega);
      if (o->has("K_f") || o->has("d_o")) o->fail_rule("followers: K_f/d_o belong to law \"orientation_free\"");
    }
    s.implicit_solver = o->choice("implicit_solver", "direct", {"direct", "jacobi"}) == "jacobi"
                            ? ImplicitSolverChoice::kJacobi
                            : ImplicitSolverChoice::kDirect;
    s.implicit_max_iters = static_cast<int>(o->integer("implicit_max_iters", 100, 1, 1000000));
    s.implicit_tol = o->number_in("implicit_tol", 1e-12, 0.0, 1.0);
    positive(*o, "implicit_tol", s.implicit_tol);
    o->finish();
    root.resolved()["followers"] = o->resolved();
  }

  // --- graph ---
  {
    auto o = root.object("graph");
    if (!o) root.fail_rule("key 'graph' is required ({\"type\": \"dynamic\", \"r\": ...} or {\"type\": \"complete\"})");
    s.graph = o->choice("type", "dynamic", {"dynamic", "complete"}) == "complete" ? GraphMode::kComplete : GraphMode::kDynamic;
    s.r = o->number("r", s.r);
    positive(*o, "r", s.r);
    s.comm = o->choice("comm", "gradient", {"gradient", "line_of_sight"}) == "line_of_sight" ? CommModel::kLineOfSight
                                                                                            : CommModel::kGradient;
    o->finish();
    root.resolved()["graph"] = o->resolved();
  }

  // --- safety ---
  {
    auto o = root.object("safety");
    SafetySpec& q = s.safety;
    if (o) {
      q.filter = o->choice("filter", "off", safety_filter_names());
      q.d_r = o->number("d_r", q.d_r);
      q.epsilon = o->number("epsilon", q.epsilon);
      q.gamma_ref = o->number("gamma_ref", q.gamma_ref);
      q.alpha = o->choice("alpha", "linear", {"linear", "cubic"}) == "cubic" ? AlphaChoice::kCubic : AlphaChoice::kLinear;
      q.alpha_gain = o->number("alpha_gain", q.alpha_gain);
      q.a_min = o->number("a_min", q.a_min);
      q.a_max = o->number("a_max", q.a_max);
      q.omega_min = o->number("omega_min", q.omega_min);
      q.omega_max = o->number("omega_max", q.omega_max);
      q.gamma_max = o->number("gamma_max", q.gamma_max);
      q.dt_guard = o->boolean("dt_guard", q.dt_guard);
      q.qp = o->choice("qp", "fast", {"fast", "cgal"}) == "cgal" ? QpBackendChoice::kCgal : QpBackendChoice::kFast;
      q.braking = o->number("braking", q.braking);
      q.margin = o->number("margin", q.margin);
      q.require_collision_free = o->boolean("require_collision_free", q.require_collision_free);
      q.obstacles = o->boolean("obstacles", q.obstacles);
      q.obstacle_margin = o->number("obstacle_margin", q.obstacle_margin);
      q.sensing_range = o->number("sensing_range", q.sensing_range);
      {  // flockbox liveness additions: always resolved (defaults listed by `flockbox keys`)
        static const nlohmann::json kNone = nlohmann::json::object();
        auto given = o->object("liveness");
        JsonReader absent(kNone, o->key_path("liveness"), o->file());
        JsonReader* lv = given ? &*given : &absent;
        auto& l = q.liveness;
        l.band_restoring = lv->boolean("band_restoring", l.band_restoring);
        l.leader_pacing = lv->boolean("leader_pacing", l.leader_pacing);
        l.deadlock_escape = lv->boolean("deadlock_escape", l.deadlock_escape);
        l.flock_spacing = lv->boolean("flock_spacing", l.flock_spacing);
        l.obstacle_detour = lv->boolean("obstacle_detour", l.obstacle_detour);
        l.leader_newton = lv->boolean("leader_newton", l.leader_newton);
        l.obstacle_halfplanes = lv->boolean("obstacle_halfplanes", l.obstacle_halfplanes);
        l.protect_initial_only = lv->boolean("protect_initial_only", l.protect_initial_only);
        l.steer_search = lv->boolean("steer_search", l.steer_search);
        l.exact_turn_rate = lv->boolean("exact_turn_rate", l.exact_turn_rate);
        l.roundoff_allowance = lv->boolean("roundoff_allowance", l.roundoff_allowance);
        l.boundary_following = lv->boolean("boundary_following", l.boundary_following);
        l.right_of_way = lv->boolean("right_of_way", l.right_of_way);
        lv->finish();
        o->resolved()["liveness"] = lv->resolved();
      }
      if (auto rb = o->object("robust")) {  // robust margins (flockbox): the declared models' bounds by default
        auto& b = q.robust;
        b.enabled = rb->boolean("enabled", b.enabled);
        // Absent: the declared model's bound (sensing.*); given: what the user knows of the sensor.
        for (auto [key, x] : {std::pair<const char*, double*>{"noise_bound", &b.noise_bound}, {"bias_bound", &b.bias_bound},
                              {"noise_std", &b.noise_std}})
          if (rb->raw(key)) *x = rb->number_in(key, 0.0, 0.0, kMaxMagnitude);
        b.gaussian_k = rb->number_in("gaussian_k", b.gaussian_k, 0.0, 100.0);
        rb->finish();
        o->resolved()["robust"] = rb->resolved();
      }
      {  // boundary_following / right_of_way parameters: always resolved
        static const nlohmann::json kNone = nlohmann::json::object();
        auto given = o->object("navigation");
        JsonReader absent(kNone, o->key_path("navigation"), o->file());
        JsonReader* nv = given ? &*given : &absent;
        auto& n = q.navigation;
        n.leader.stall_time = nv->number("stall_time", n.leader.stall_time);
        n.leader.progress_distance = nv->number("progress_distance", n.leader.progress_distance);
        n.leader.hit_range = nv->number("hit_range", n.leader.hit_range);
        n.leader.follow_distance = nv->number("follow_distance", n.leader.follow_distance);
        n.leader.follow_gain = nv->number("follow_gain", n.leader.follow_gain);
        n.leader.follow_speed = nv->number("follow_speed", n.leader.follow_speed);
        n.leader.follow_timeout = nv->number("follow_timeout", n.leader.follow_timeout);
        n.corridor_length = nv->number("corridor_length", n.corridor_length);
        n.corridor_width = nv->number("corridor_width", n.corridor_width);
        n.corridor_gain = nv->number("corridor_gain", n.corridor_gain);
        try {
          validate(n.leader);
        } catch (const std::invalid_argument& e) {
          nv->fail_rule(e.what());
        }
        positive(*nv, "corridor_length", n.corridor_length);
        positive(*nv, "corridor_width", n.corridor_width);
        if (!(n.corridor_gain >= 0.0 && std::isfinite(n.corridor_gain))) nv->fail("corridor_gain", n.corridor_gain, "must be >= 0");
        nv->finish();
        o->resolved()["navigation"] = nv->resolved();
      }
      positive(*o, "epsilon", q.epsilon);
      positive(*o, "alpha_gain", q.alpha_gain);
      if (q.gamma_ref < 0) o->fail("gamma_ref", q.gamma_ref, "must be >= 0");
      if (!(q.a_min < 0 && q.a_max > 0)) o->fail("a_min", q.a_min, "need a_min < 0 < a_max (braking must be admissible)");
      if (!(q.omega_min < 0 && q.omega_max > 0)) o->fail("omega_min", q.omega_min, "need omega_min < 0 < omega_max");
      if (q.gamma_max < 0) o->fail("gamma_max", q.gamma_max, "must be >= 0 (0 = no cap)");
      if (q.braking < 0 || q.braking > std::min(-q.a_min, q.a_max))
        o->fail("braking", q.braking, "must be in [0, min(-a_min, a_max)] = [0, " + fmt(std::min(-q.a_min, q.a_max)) + "]");
      if (q.margin < 0) o->fail("margin", q.margin, "must be >= 0");
      positive(*o, "sensing_range", q.sensing_range);
      for (const auto& [key, x] : {std::pair<const char*, double>{"d_r", q.d_r}, {"gamma_ref", q.gamma_ref},
                                   {"a_min", q.a_min}, {"a_max", q.a_max}, {"omega_min", q.omega_min},
                                   {"omega_max", q.omega_max}, {"gamma_max", q.gamma_max}, {"margin", q.margin},
                                   {"obstacle_margin", q.obstacle_margin}})
        magnitude(*o, key, x);
      if (q.obstacles && !(q.obstacle_margin >= 0.0)) o->fail("obstacle_margin", q.obstacle_margin, "must be >= 0");
      if (q.obstacles && !(q.sensing_range > q.obstacle_margin))
        o->fail("sensing_range", q.sensing_range,
                "must be > safety.obstacle_margin (the obstacle cap needs sensing_range - obstacle_margin > 0)");
      o->finish();
      root.resolved()["safety"] = o->resolved();
    }
    if (!(q.d_r > 0)) root.fail("safety.d_r", q.d_r, "rule r > d* > d_r > 0 broken: d_r must be > 0");
    if (s.graph == GraphMode::kDynamic || q.filter != FilterKind::kOff) {
      if (!(s.r > s.d_star))
        root.fail("graph.r", s.r, "rule r > d* > d_r > 0 broken: r = " + fmt(s.r) + " <= d* = " + fmt(s.d_star));
      if (!(s.d_star > q.d_r))
        root.fail("safety.d_r", q.d_r,
                  "rule r > d* > d_r > 0 broken: d_r = " + fmt(q.d_r) + " >= d* = " + fmt(s.d_star));
    }
    if (q.filter != FilterKind::kOff && s.graph == GraphMode::kComplete)
      root.fail("safety.filter", q.filter,
                "the CBF filter needs graph.type = \"dynamic\" (edges exist while mu < r)");
  }

  // --- actuation ---
  {
    auto o = root.object("actuation");
    if (o) {
      s.actuation = o->choice("mode", "velocity", {"velocity", "force"}) == "force" ? ActuationMode::kForce
                                                                                  : ActuationMode::kVelocity;
      s.k_a = o->number("k_a", s.k_a);
      positive(*o, "k_a", s.k_a);
      s.friction = o->number_in("friction", s.friction, 0.0, 1000.0);
      s.restitution = o->number("restitution", s.restitution);
      s.torque_gain = o->number("torque_gain", s.torque_gain);
      if (s.friction < 0) o->fail("friction", s.friction, "must be >= 0");
      if (s.restitution < 0 || s.restitution > 1) o->fail("restitution", s.restitution, "must be in [0, 1]");
      positive(*o, "torque_gain", s.torque_gain);
      o->finish();
      root.resolved()["actuation"] = o->resolved();
    }
  }

  // --- world ---
  nlohmann::json clutter_spec;
  {
    auto o = root.object("world");
    if (o) {
      if (auto a = o->object("arena")) {
        s.arena.enabled = true;
        for (const char* k : {"xmin", "ymin", "xmax", "ymax"})
          if (!a->has(k)) a->fail_rule("key '" + a->key_path(k) + "' is required");
        const auto extent = [&](const char* k) { return a->number_in(k, 0.0, -kWorldExtent, kWorldExtent, "m (the world extent)"); };
        s.arena.xmin = extent("xmin");
        s.arena.ymin = extent("ymin");
        s.arena.xmax = extent("xmax");
        s.arena.ymax = extent("ymax");
        s.arena.wall_thickness = a->number("wall_thickness", 0.2);
        length(*a, "wall_thickness", s.arena.wall_thickness);
        if (!(s.arena.xmax > s.arena.xmin && s.arena.ymax > s.arena.ymin))
          a->fail("xmax", s.arena.xmax, "arena needs xmax > xmin and ymax > ymin");
        a->finish();
        o->resolved()["arena"] = a->resolved();
      }
      if (const auto* obs = o->raw("obstacles")) {
        if (!obs->is_array()) o->fail("obstacles", *obs, "must be an array");
        if (static_cast<long>(obs->size()) > kMaxObstacles)
          o->fail("obstacles", "[" + std::to_string(obs->size()) + " entries]",
                  "at most " + std::to_string(kMaxObstacles) + " obstacles (stated input limit)");
        for (size_t i = 0; i < obs->size(); ++i) s.obstacles.push_back(read_obstacle((*obs)[i], *o, i));
      }
      if (const auto* c = o->raw("clutter")) clutter_spec = *c;
      if (const auto* m = o->raw("map")) o->resolved()["map"] = *m;
      o->finish();
      root.resolved()["world"] = o->resolved();
    }
  }

  // --- sensing and metrics ---
  // The noise and radio streams follow the run's seed unless sensing.noise_seed is given.
  s.sensing.seed = splitmix64(s.seed ^ 0x6e6f697365ull);
  s.comm_seed = splitmix64(s.seed ^ 0x636f6d6dull);
  if (auto o = root.object("sensing")) {
    GradientNoiseDef& g = s.sensing;
    g.noise_std = o->number_in("noise_std", 0.0, 0.0, kMaxMagnitude);
    g.noise_bound = o->number_in("noise_bound", 0.0, 0.0, kMaxMagnitude);
    g.bias_bound = o->number_in("bias_bound", 0.0, 0.0, kMaxMagnitude);
    g.hessian_noise = o->number_in("hessian_noise", 0.0, 0.0, 0.99);
    if (o->raw("noise_seed")) g.seed = o->seed("noise_seed", 7);
    o->finish();
    root.resolved()["sensing"] = o->resolved();
  }
  if (auto o = root.object("comm")) {
    s.comm_delay_steps = static_cast<int>(o->integer("delay_steps", 0, 0, 1000));
    s.comm_jitter_steps = static_cast<int>(o->integer("delay_jitter_steps", 0, 0, 1000));
    s.comm_loss = o->number_in("loss", 0.0, 0.0, 0.99);
    if (auto b = o->object("burst_loss")) {
      s.comm_p_gb = b->number_in("p_gb", 0.0, 0.0, 1.0);
      s.comm_p_bg = b->number_in("p_bg", 1.0, 0.0, 1.0);
      if (s.comm_p_gb > 0.0 && !(s.comm_p_bg > 0.0))
        b->fail("p_bg", s.comm_p_bg, "must be > 0 when p_gb > 0 (a link would stay lost for ever)");
      b->finish();
      o->resolved()["burst_loss"] = b->resolved();
    }
    o->finish();
    root.resolved()["comm"] = o->resolved();
  }
  if (auto o = root.object("metrics")) {
    s.source_tolerance = o->number("source_tolerance", s.source_tolerance);
    s.deadlock_speed = o->number("deadlock_speed", s.deadlock_speed);
    s.deadlock_time = o->number("deadlock_time", s.deadlock_time);
    positive(*o, "source_tolerance", s.source_tolerance);
    positive(*o, "deadlock_speed", s.deadlock_speed);
    positive(*o, "deadlock_time", s.deadlock_time);
    o->finish();
    root.resolved()["metrics"] = o->resolved();
  }
  if (auto o = root.object("render")) s.render = read_render(*o, root);
  root.finish();
  s.json = root.resolved();

  // --- derived: obstacles from clutter/map generators, then initial states ---
  add_generated_obstacles(s, clutter_spec);
  resolve_initial_conditions(s);
  // Last: the estimate needs the initial states (the edges of the initial graph).
  const MemoryEstimate memory = estimate_memory(s, static_cast<double>(memory_limit_mb));
  if (const std::string why = memory_refusal(memory, memory_limit_mb); !why.empty())
    throw ScenarioError(source + ": scenario '" + s.name + "' (" + std::to_string(s.n) + " agents) " + why);
  return s;
}

std::vector<std::string> scenario_warnings(const Scenario& s) {
  std::vector<std::string> w;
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
    const Vec2 start = s.initial.at(static_cast<std::size_t>(s.leader)).p;
    const Reachability r = disc_reachable(s.obstacles, s.arena, s.radius, start, src, s.source_tolerance);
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
