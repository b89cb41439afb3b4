#include "scenario/scenario_family.hpp"

#include "scenario/input_limits.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "core/math_types.hpp"
#include "core/random.hpp"
#include "scenario/json_input.hpp"
#include "scenario/json_reader.hpp"
#include "scenario/seed.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

// Family value forms, read through the one JsonReader (kGeneratorDialect: a null is the key left out;
// finish() refuses the keys no one read).

// A number or [lo, hi] with lo <= hi, both in [min, max] (open at min when strict).
DrawRange range(JsonReader& o, const std::string& k, DrawRange def, double min, double max, bool strict_min,
                const std::string& what) {
  const json* p = o.raw(k);
  if (!p) return def;
  const json& v = *p;
  DrawRange r;
  if (v.is_number()) {
    r.lo = r.hi = v.get<double>();
  } else if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number()) {
    r.lo = v[0].get<double>();
    r.hi = v[1].get<double>();
  } else {
    o.fail(k, v, "must be a number or a range [lo, hi] (" + what + ")");
  }
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) o.fail(k, v, "must be finite");
  if (r.lo > r.hi) o.fail(k, v, "a range [lo, hi] needs lo <= hi");
  const bool low_bad = strict_min ? !(r.lo > min) : !(r.lo >= min);
  if (low_bad || r.hi > max)
    o.fail(k, v, std::string("must lie in ") + (strict_min ? "(" : "[") + short_number(min) + ", " + short_number(max) +
                     "] (" + what + ")");
  return r;
}
std::pair<int, int> int_range(JsonReader& o, const std::string& k, std::pair<int, int> def, int min, int max,
                              const std::string& what) {
  const json* p = o.raw(k);
  if (!p) return def;
  const json& v = *p;
  auto is_int = [](const json& x) { return x.is_number_integer(); };
  long lo = 0, hi = 0;
  if (is_int(v)) {
    lo = hi = v.get<long>();
  } else if (v.is_array() && v.size() == 2 && is_int(v[0]) && is_int(v[1])) {
    lo = v[0].get<long>();
    hi = v[1].get<long>();
  } else {
    o.fail(k, v, "must be an integer or an integer range [lo, hi] (" + what + ")");
  }
  if (lo > hi) o.fail(k, v, "a range [lo, hi] needs lo <= hi");
  if (lo < min || hi > max) o.fail(k, v, "must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "] (" + what + ")");
  return {static_cast<int>(lo), static_cast<int>(hi)};
}
// A string or a non-empty array of strings, each one of `choices`.
std::vector<std::string> choices(JsonReader& o, const std::string& k, std::vector<std::string> def,
                                 const std::vector<std::string>& choices) {
  const json* p = o.raw(k);
  if (!p) return def;
  const json& v = *p;
  std::vector<std::string> out;
  if (v.is_string()) out.push_back(v.get<std::string>());
  else if (v.is_array() && !v.empty())
    for (const auto& e : v) {
      if (!e.is_string()) o.fail(k, v, "must be a string or a non-empty array of strings");
      out.push_back(e.get<std::string>());
    }
  else o.fail(k, v, "must be a string or a non-empty array of strings");
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
  for (const auto& s : out)
    if (std::find(choices.begin(), choices.end(), s) == choices.end()) o.fail(k, v, "each must be one of " + list);
  return out;
}
// A finite number > min (strict) or >= min.
double number_above(JsonReader& o, const std::string& k, double def, double min, bool strict) {
  const json* p = o.raw(k);
  if (!p) return def;
  const json& v = *p;
  if (!v.is_number() || !std::isfinite(v.get<double>())) o.fail(k, v, "must be a finite number");
  const double x = v.get<double>();
  if (strict ? !(x > min) : !(x >= min)) o.fail(k, v, std::string("must be ") + (strict ? "> " : ">= ") + short_number(min));
  return x;
}

constexpr double kInf = 1e300;

void read_field(JsonReader& o, FamilyDef& d) {
  d.field = choices(o, "type", {d.field}, {"quadratic", "log_cosh"}).at(0);
  if (const json* t = o.raw("type"); t && !t->is_string()) o.fail("type", *t, "must be one string");
  d.lambda_max = range(o, "lambda_max", d.lambda_max, 0.0, kInf, true, "lambda_max(H), signal/m^2");
  d.spread = range(o, "spread", d.spread, 1.0, kInf, false, "lambda_max / lambda_min");
  d.rotation_deg = range(o, "rotation_deg", d.rotation_deg, -kInf, kInf, false, "deg");
  const bool lc = d.field == "log_cosh";
  for (const char* k : {"ridges", "ridge_weight", "ridge_scale", "beta"})
    if (!lc && o.has(k)) o.fail(k, *o.raw(k), "applies to field type \"log_cosh\" only");
  std::tie(d.ridges_lo, d.ridges_hi) = int_range(o, "ridges", {d.ridges_lo, d.ridges_hi}, 1, 16, "ridge terms");
  d.ridge_weight = range(o, "ridge_weight", d.ridge_weight, 0.0, kInf, true, "|w_k|, signal/m");
  d.ridge_scale = range(o, "ridge_scale", d.ridge_scale, 0.0, kInf, true, "s_k, signal");
  d.beta = range(o, "beta", d.beta, 0.0, kInf, false, "ridge weight beta");
}

FamilyClutterDef read_clutter(JsonReader& o) {
  FamilyClutterDef c;
  const json* t = o.raw("type");
  const bool walls = t && t->is_string() && (*t == "trap" || *t == "doorway" || *t == "double_doorway");
  c.type = choices(o, "type", {c.type}, {"forest", "uniform", "trap", "doorway", "double_doorway"}).at(0);
  if (!walls) {
    c.density = range(o, "density", c.density, 0.0, 0.5, false, "covered fraction");
    c.radius = range(o, "radius", c.radius, 0.0, kInf, true, "m");
    c.min_gap = number_above(o, "min_gap", c.min_gap, 0.0, false);
    c.extent = range(o, "extent", c.extent, 0.0, 2.0, true, "clutter square side / source distance");
  } else {
    c.shapes = choices(o, "shape", c.shapes, {"U", "L"});
    c.at = range(o, "at", c.at, 0.0, 1.0, true, "wall position along the start-source line / source distance");
    c.width = range(o, "width", c.width, 0.0, kInf, true, "m, trap base or doorway gap");
    c.depth = range(o, "depth", c.depth, 0.0, kInf, true, "m, trap arm length");
    c.length = range(o, "length", c.length, 0.0, kInf, true, "m, doorway wall length");
    c.offset = range(o, "offset", c.offset, -kInf, kInf, false, "fraction of width off the line");
    c.thickness = number_above(o, "thickness", c.thickness, 0.0, true);
    if (c.type == "double_doorway") c.spacing = range(o, "spacing", c.spacing, 0.0, kInf, true, "m between the walls");
  }
  o.finish();
  if ((c.type == "doorway" || c.type == "double_doorway") && c.length.lo <= c.width.hi)
    o.fail("length", json{c.length.lo, c.length.hi}, "must exceed the gap width (doorway)");
  return c;
}

void read_comm(JsonReader& o, FamilyDef& d) {
  std::tie(d.delay_lo, d.delay_hi) = int_range(o, "delay_steps", {d.delay_lo, d.delay_hi}, 0, 1000, "steps");
  std::tie(d.jitter_lo, d.jitter_hi) = int_range(o, "delay_jitter_steps", {d.jitter_lo, d.jitter_hi}, 0, 1000, "steps");
  d.loss = range(o, "loss", d.loss, 0.0, 0.99, false, "mean fraction of messages lost");
  d.burst_length = range(o, "burst_length", d.burst_length, 0.0, 1e6, false, "mean burst length, steps; 0 = iid");
  o.finish();
  if (d.burst_length.lo > 0.0 && d.burst_length.lo < 1.0)
    o.fail("burst_length", *o.raw("burst_length"), "must be 0 (iid loss) or >= 1 step");
  // Bursts of mean length b reach a mean loss of at most b/(1 + b) (p_gb = loss/(b (1 − loss)) ≤ 1).
  if (d.burst_length.lo >= 1.0 && d.loss.hi > d.burst_length.lo / (1.0 + d.burst_length.lo))
    o.fail("loss", *o.raw("loss"),
           "bursts of mean length " + short_number(d.burst_length.lo) + " reach a mean loss of at most " +
               short_number(d.burst_length.lo / (1.0 + d.burst_length.lo)) + " (burst_length / (1 + burst_length))");
}

void read_level(JsonReader& o, FamilyDef& d) {
  const json* axis = o.raw("axis");
  if (!axis || !axis->is_string() || axis->get<std::string>().empty())
    o.fail("axis", axis ? *axis : json(), "is required: a non-empty axis label (a string)");
  const json* value = o.raw("value");
  if (!value || !value->is_number() || !std::isfinite(value->get<double>()))
    o.fail("value", value ? *value : json(), "is required: a finite number (the level on the axis)");
  d.level_axis = axis->get<std::string>();
  d.level_value = value->get<double>();
  o.finish();
}

// The radius rule d_r >= 2·radius·A must hold for every draw (A = sup curvature of the field).
void check_radius_rule(const JsonReader& s, const FamilyDef& d) {
  const bool lc = d.field == "log_cosh";
  const double a_max = 2.0 * d.lambda_max.hi + (lc ? d.beta.hi * d.ridges_hi * d.ridge_weight.hi * d.ridge_weight.hi / d.ridge_scale.lo : 0.0);
  const double a_min = 2.0 * d.lambda_max.lo + (lc ? d.beta.lo * d.ridges_lo * d.ridge_weight.lo * d.ridge_weight.lo / d.ridge_scale.hi : 0.0);
  const double need_max = 2.0 * d.agent_radius * a_max, need_min = 2.0 * d.agent_radius * a_min;
  const json dr = {d.d_r.lo, d.d_r.hi};
  if (d.d_r.hi < need_min)
    s.fail("band.d_r", dr,
           "breaks the radius rule d_r >= 2*radius*A for every draw (smallest A = " + short_number(a_min) +
               " needs d_r >= " + short_number(need_min) + ", radius " + short_number(d.agent_radius) + " m)");
  if (d.d_r.hi < need_max)
    s.fail("band.d_r", dr,
           "breaks the radius rule d_r >= 2*radius*A for some draws (largest A = " + short_number(a_max) +
               " needs d_r >= " + short_number(need_max) + ", radius " + short_number(d.agent_radius) + " m)");
}

FamilyDef parse_family(const json& f, const std::string& path, const std::string& file) {
  JsonReader s(f, path, file, kGeneratorDialect);
  FamilyDef d;
  if (!s.raw("name")) s.fail("name", json(), "is required (a family name)");
  d.name = s.string("name", "");
  if (d.name.empty() || d.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                            std::string::npos)
    s.fail("name", d.name, "must be non-empty, letters, digits, '_' or '-'");
  d.description = s.string("description", "");
  std::tie(d.n_lo, d.n_hi) = int_range(s, "n", {d.n_lo, d.n_hi}, 2, 1000, "agents, leader included");
  d.laws = choices(s, "law", d.laws, {"orientation_free", "orientation_based"});
  d.actuations = choices(s, "actuation", d.actuations, {"velocity", "force"});
  if (auto o = s.object("field")) {
    read_field(*o, d);
    o->finish();
  }
  if (auto o = s.object("source")) {
    d.source_distance = range(*o, "distance", d.source_distance, 0.0, kInf, true, "m from the start centre");
    d.source_bearing_deg = range(*o, "bearing_deg", d.source_bearing_deg, -kInf, kInf, false, "deg");
    o->finish();
  }
  if (auto o = s.object("band")) {
    d.d_r = range(*o, "d_r", d.d_r, 0.0, kInf, true, "signal/m");
    d.c1 = range(*o, "c1", d.c1, 1.0, kInf, true, "d* = c1 d_r, rule r > d* > d_r");
    d.c2 = range(*o, "c2", d.c2, 1.0, kInf, true, "r = c2 d*, rule r > d* > d_r");
    o->finish();
  }
  if (auto o = s.object("agents")) {
    d.agent_radius = number_above(*o, "radius", d.agent_radius, 0.0, true);
    d.start_min_gap = number_above(*o, "min_gap", d.start_min_gap, 0.0, false);
    d.start_side_factor = number_above(*o, "side_factor", d.start_side_factor, 0.0, true);
    o->finish();
  }
  if (auto o = s.object("leader")) {
    d.k_v = range(*o, "k_v", d.k_v, 0.0, kInf, true, "eq:SS gain");
    d.k_omega = range(*o, "k_omega", d.k_omega, 0.0, kInf, true, "eq:SS gain");
    o->finish();
  }
  if (auto o = s.object("followers")) {
    d.K_f = range(*o, "K_f", d.K_f, 0.0, kInf, true, "orientation-free gain");
    d.d_o = range(*o, "d_o", d.d_o, 0.0, kInf, true, "orientation-free offset, m");
    d.k_fv = range(*o, "k_fv", d.k_fv, 0.0, kInf, true, "orientation-based gain");
    d.k_fomega = range(*o, "k_fomega", d.k_fomega, 0.0, kInf, true, "orientation-based gain");
    o->finish();
  }
  if (auto o = s.object("clutter")) d.clutter = read_clutter(*o);
  if (auto o = s.object("sensing")) {
    d.noise_bound = range(*o, "noise_bound", d.noise_bound, 0.0, 1.0, false, "epsilon / d_r");
    d.bias_bound = range(*o, "bias_bound", d.bias_bound, 0.0, 1.0, false, "beta / d_r");
    d.noise_std = range(*o, "noise_std", d.noise_std, 0.0, 1.0, false, "sigma / d_r");
    d.hessian_noise = range(*o, "hessian_noise", d.hessian_noise, 0.0, 0.99, false, "eta, relative Hessian error");
    o->finish();
  }
  if (auto o = s.object("comm")) read_comm(*o, d);
  if (auto o = s.object("level")) read_level(*o, d);
  d.duration = number_above(s, "duration", d.duration, 0.0, true);
  d.dt = number_above(s, "dt", d.dt, 0.0, true);
  if (!(d.dt >= kMinDt && d.dt <= kMaxDt)) s.fail("dt", d.dt, "must be in [1e-06, 0.1] s");
  if (d.duration / d.dt > 1e7) s.fail("duration", d.duration, "more than 1e7 steps");
  if (const json* o = s.raw("overrides")) {
    if (!o->is_object()) s.fail("overrides", *o, "must be an object {\"dotted.key\": value}");
    d.overrides = *o;
  }
  s.finish();
  check_radius_rule(s, d);
  return d;
}

double draw(Rng& rng, const DrawRange& r) { return r.lo == r.hi ? r.lo : rng.uniform(r.lo, r.hi); }
int draw_int(Rng& rng, int lo, int hi) { return lo + static_cast<int>(rng.index(static_cast<std::uint64_t>(hi - lo + 1))); }
const std::string& pick(Rng& rng, const std::vector<std::string>& v) { return v[rng.index(v.size())]; }

// A trap (U or L, opening toward the start at the origin) or a doorway across the start–source line, as
// world.clutter "corridor" walls. Walls are perpendicular to the line: u along it, w across it.
json wall_clutter(const FamilyClutterDef& c, const Vec2& src, Rng& rng) {
  const double dist = src.norm();
  const Vec2 u = src / dist, w(-u.y(), u.x());
  const double at = draw(rng, c.at) * dist, width = draw(rng, c.width), offset = draw(rng, c.offset);
  auto pt = [&](double along, double across) {
    const Vec2 p = along * u + across * w;
    return json{p.x(), p.y()};
  };
  json walls = json::array();
  if (c.type == "trap") {
    const std::string& shape = pick(rng, c.shapes);
    const double depth = draw(rng, c.depth), mid = offset * width, h = 0.5 * width;
    walls.push_back({{"from", pt(at, mid - h)}, {"to", pt(at, mid + h)}});
    walls.push_back({{"from", pt(at, mid + h)}, {"to", pt(at - depth, mid + h)}});
    if (shape == "U") walls.push_back({{"from", pt(at, mid - h)}, {"to", pt(at - depth, mid - h)}});
  } else {
    const double length = draw(rng, c.length);
    // The gap's centre as a fraction of the wall (from −length/2 to +length/2 across the line).
    const double gap_at = std::clamp(0.5 + offset * width / length, 0.0, 1.0);
    walls.push_back({{"from", pt(at, -0.5 * length)}, {"to", pt(at, 0.5 * length)},
                     {"gaps", json::array({{{"at", gap_at}, {"width", width}}})}});
    if (c.type == "double_doorway") {  // the second gap on the other side: an S-shaped route
      const double beyond = at + draw(rng, c.spacing);
      const double gap2_at = std::clamp(0.5 - offset * width / length, 0.0, 1.0);
      walls.push_back({{"from", pt(beyond, -0.5 * length)}, {"to", pt(beyond, 0.5 * length)},
                       {"gaps", json::array({{{"at", gap2_at}, {"width", width}}})}});
    }
  }
  const double reach = 0.5 * std::max(width, c.length.hi) + c.depth.hi + (c.type == "double_doorway" ? c.spacing.hi : 0.0) + dist;
  return {{"type", "corridor"},
          {"region", {{"min", {-reach, -reach}}, {"max", {reach, reach}}}},
          {"thickness", c.thickness},
          {"walls", walls}};
}

// The draws of one (family, seed), in the family's fixed draw order.
struct FamilyField {
  double l1 = 0.0, l2 = 0.0, rot = 0.0, beta = 0.0;
  json terms = json::array();
  double A = 0.0;  ///< = the field's curvature_upper()
  double B = 0.0;  ///< = curvature_lower()
};

struct FamilyGeometry {
  double dist = 0.0;
  Vec2 src{0.0, 0.0};
  double d_r = 0.0, d_star = 0.0, r = 0.0;
  double k_v = 0.0, k_omega = 0.0, K_f = 0.0, d_o = 0.0, k_fv = 0.0, k_fomega = 0.0;
};

struct FamilySensing {
  json sensing, comm;
  GradientNoiseDef noise = DefaultGradientNoiseDef();
};

struct FamilyDraws {
  int n = 0;
  std::string law, actuation;
  FamilyField field;
  FamilyGeometry geo;
  json clutter;
  FamilySensing sensing;
};

FamilyField draw_field(Rng& rng, const FamilyDef& f) {
  FamilyField F;
  F.l1 = draw(rng, f.lambda_max);
  F.l2 = F.l1 / draw(rng, f.spread);
  F.rot = draw(rng, f.rotation_deg);
  const bool lc = f.field == "log_cosh";
  F.beta = draw(rng, f.beta);
  const int ridges = draw_int(rng, f.ridges_lo, f.ridges_hi);
  double ridge_curv = 0.0;
  for (int k = 0; k < ridges; ++k) {
    const double ang = rng.uniform(0.0, std::numbers::pi);
    const double w = draw(rng, f.ridge_weight), sc = draw(rng, f.ridge_scale);
    F.terms.push_back({{"w", {w * std::cos(ang), w * std::sin(ang)}}, {"s", sc}});
    ridge_curv += w * w / sc;
  }
  F.A = 2.0 * F.l1 + (lc ? F.beta * ridge_curv : 0.0);
  F.B = 2.0 * F.l2;
  return F;
}

FamilyGeometry draw_geometry(Rng& rng, const FamilyDef& f, double A) {
  FamilyGeometry g;
  g.dist = draw(rng, f.source_distance);
  const double bearing = draw(rng, f.source_bearing_deg) * std::numbers::pi / 180.0;
  g.src = Vec2(g.dist * std::cos(bearing), g.dist * std::sin(bearing));
  const double need = 2.0 * f.agent_radius * A;  // radius rule
  g.d_r = draw(rng, DrawRange{std::max(f.d_r.lo, need), f.d_r.hi});
  g.d_star = g.d_r * draw(rng, f.c1);
  g.r = g.d_star * draw(rng, f.c2);
  g.k_v = draw(rng, f.k_v);
  g.k_omega = draw(rng, f.k_omega);
  g.K_f = draw(rng, f.K_f);
  g.d_o = draw(rng, f.d_o);
  g.k_fv = draw(rng, f.k_fv);
  g.k_fomega = draw(rng, f.k_fomega);
  return g;
}

// Null without a clutter axis; walls for traps and doorways, else a random layer between start and source.
json draw_clutter(Rng& rng, const FamilyDef& f, const FamilyGeometry& g) {
  if (!f.clutter) return json();
  const FamilyClutterDef& c = *f.clutter;
  if (c.type == "trap" || c.type == "doorway" || c.type == "double_doorway") return wall_clutter(c, g.src, rng);
  const double half = 0.5 * draw(rng, c.extent) * g.dist;
  const double density = draw(rng, c.density);
  const Vec2 mid = 0.5 * g.src;
  json clutter = {{"type", c.type},
                  {"region", {{"min", {mid.x() - half, mid.y() - half}}, {"max", {mid.x() + half, mid.y() + half}}}},
                  {"density", density},
                  {"radius_min", c.radius.lo},
                  {"radius_max", c.radius.hi},
                  {"min_gap", c.min_gap},
                  {"max_attempts", 20000}};
  if (c.type == "uniform") {
    clutter["box_fraction"] = 0.5;
    clutter["half_extent_min"] = c.radius.lo;
    clutter["half_extent_max"] = c.radius.hi;
  }
  return clutter;
}

FamilySensing draw_sensing_and_radio(Rng& rng, const FamilyDef& f, double d_r) {
  const double eps = draw(rng, f.noise_bound) * d_r, bias = draw(rng, f.bias_bound) * d_r;
  const double sigma = draw(rng, f.noise_std) * d_r, eta = draw(rng, f.hessian_noise);
  const int delay = draw_int(rng, f.delay_lo, f.delay_hi), jitter = draw_int(rng, f.jitter_lo, f.jitter_hi);
  const double loss = draw(rng, f.loss), burst = draw(rng, f.burst_length);
  FamilySensing out;
  json& sensing = out.sensing;
  json& comm = out.comm;
  if (eps > 0) sensing["noise_bound"] = eps;
  if (bias > 0) sensing["bias_bound"] = bias;
  if (sigma > 0) sensing["noise_std"] = sigma;
  if (eta > 0) sensing["hessian_noise"] = eta;
  if (delay > 0) comm["delay_steps"] = delay;
  if (jitter > 0) comm["delay_jitter_steps"] = jitter;
  if (loss > 0 && burst >= 1.0) {  // Gilbert–Elliott with the same mean: π_bad = p_gb/(p_gb + p_bg) = loss
    const double p_bg = 1.0 / burst;
    comm["burst_loss"] = {{"p_gb", std::min(1.0, loss * p_bg / (1.0 - loss))}, {"p_bg", p_bg}};
  } else if (loss > 0) {
    comm["loss"] = loss;
  }
  out.noise.noise_bound = eps;
  out.noise.bias_bound = bias;
  out.noise.noise_std = sigma;
  return out;
}

FamilyDraws draw_family(const FamilyDef& f, std::uint64_t seed) {
  // One stream per (family, seed); draws in a fixed order, whatever is used.
  Rng rng(splitmix64(fnv1a(f.name) ^ splitmix64(seed)));
  FamilyDraws D;
  D.n = draw_int(rng, f.n_lo, f.n_hi);
  D.law = pick(rng, f.laws);
  D.actuation = pick(rng, f.actuations);
  D.field = draw_field(rng, f);
  D.geo = draw_geometry(rng, f, D.field.A);
  D.clutter = draw_clutter(rng, f, D.geo);
  // Sensing and radio draws come last (files without these axes draw what they drew before).
  D.sensing = draw_sensing_and_radio(rng, f, D.geo.d_r);
  return D;
}

// The scenario document before the start is fixed: agents drawn at random in a square of `side`.
json family_base_document(const FamilyDef& f, std::uint64_t seed, const FamilyDraws& D, double side) {
  const FamilyField& F = D.field;
  const FamilyGeometry& g = D.geo;
  json d;
  d["name"] = f.name + "_" + std::to_string(seed);
  d["description"] = "Generated by scenario family '" + f.name + "', seed " + std::to_string(seed) + ".";
  d["seed"] = seed;
  d["dt"] = f.dt;
  d["steps"] = std::max(1L, std::lround(f.duration / f.dt));
  d["record_every"] = 10;
  d["field"] = {{"type", f.field}, {"eigenvalues", {F.l1, F.l2}}, {"rotation_deg", F.rot}, {"center", {g.src.x(), g.src.y()}}};
  if (f.field == "log_cosh") {
    d["field"]["beta"] = F.beta;
    d["field"]["terms"] = F.terms;
  }
  d["agents"] = {{"count", D.n},
                 {"leader", 0},
                 {"radius", f.agent_radius},
                 {"density", 1.0},
                 {"random", {{"region", {-side / 2, -side / 2, side / 2, side / 2}}, {"min_gap", f.start_min_gap}}}};
  d["leader"] = {{"k_v", g.k_v}, {"k_omega", g.k_omega}};
  if (D.law == "orientation_free")
    d["followers"] = {{"law", D.law}, {"d_star", g.d_star}, {"K_f", g.K_f}, {"d_o", g.d_o}};
  else
    d["followers"] = {{"law", D.law}, {"d_star", g.d_star}, {"k_fv", g.k_fv}, {"k_fomega", g.k_fomega}};
  d["graph"] = {{"type", "dynamic"}, {"r", g.r}};
  d["safety"] = {{"filter", "paper"}, {"d_r", g.d_r}};
  d["actuation"] = {{"mode", D.actuation}, {"k_a", 5.0}};
  if (!D.sensing.sensing.is_null()) d["sensing"] = D.sensing.sensing;
  if (!D.sensing.comm.is_null()) d["comm"] = D.sensing.comm;
  return d;
}

void apply_overrides(const FamilyDef& f, json& doc) {
  for (auto it = f.overrides.begin(); it != f.overrides.end(); ++it) set_dotted(doc, it.key(), it.value());
}

}  // namespace

std::uint64_t scenario_hash(const json& doc) { return fnv1a(doc.dump()); }

std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& what) {
  std::vector<std::uint64_t> out;
  std::set<std::uint64_t> seen;
  auto bad = [&](const std::string& rule) { throw ScenarioError(what + " = \"" + text + "\": " + rule); };
  auto parse_u = [&](const std::string& t) -> std::uint64_t {
    const auto s = seed_from_text(t);
    if (!s) bad("'" + t + "' is not a seed: must be seeds like 1-50, 7 or 1,4,9 where " + kSeedRule);
    return *s;
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t dash = part.find('-');
    std::uint64_t lo = 0, hi = 0;
    if (dash == std::string::npos || dash == 0) lo = hi = parse_u(part);  // "-1" is a negative seed, not a range
    else {
      lo = parse_u(part.substr(0, dash));
      hi = parse_u(part.substr(dash + 1));
    }
    if (lo > hi) bad("a range a-b needs a <= b");
    if (hi - lo > 100000 || out.size() > 100000) bad("at most 100000 seeds");
    for (std::uint64_t k = lo;; ++k) {  // stops at hi itself: k <= hi never fails for hi = 2^64 - 1
      if (!seen.insert(k).second) bad("seeds must be distinct");
      out.push_back(k);
      if (k == hi) break;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

json family_scenario(const FamilyDef& f, std::uint64_t seed) {
  const FamilyDraws D = draw_family(f, seed);
  const double r = D.geo.r, d_r = D.geo.d_r;
  // The robust filter assumes the measured initial edges 6E below r (docs/safety.md §Robust margins, A5').
  const double E = D.sensing.noise.certified_error(4.0);  // the default safety.flockbox.robust.gaussian_k
  const double clearance = std::min(0.5, 0.02 + 6.0 * E / (r - d_r));
  const double side = std::max(1.5, f.start_side_factor * std::sqrt(static_cast<double>(D.n)) * r / std::sqrt(D.field.A * D.field.B));
  json d = family_base_document(f, seed, D, side);

  // Pass 1: the loader grows the start (connected, every edge inside the band: some filter is on; no edge
  // within 2 % of r − d_r below r, so every filter, the flockbox filter's margin δ included, starts inside).
  json first = d;
  first["agents"]["random"]["upper_clearance"] = clearance;
  apply_overrides(f, first);
  const Scenario drawn = load_scenario(first, "family '" + f.name + "' seed " + std::to_string(seed));
  // Pass 2: the start listed, so every filter gets the same one; clutter keeps out of it.
  json init = json::array();
  for (const InitialAgentState& st : drawn.initial) init.push_back({st.p.x(), st.p.y(), st.theta});
  d["agents"].erase("random");
  d["agents"]["initial"] = init;
  d["safety"]["filter"] = "off";
  if (!D.clutter.is_null()) {
    d["world"] = {{"clutter", D.clutter}};
    d["safety"]["obstacles"] = true;
  }
  apply_overrides(f, d);
  d["safety"]["filter"] = "off";
  return d;
}

FamilySet parse_families(const nlohmann::ordered_json& odoc, const std::string& file) {
  const json doc(odoc);
  JsonReader top(doc, "", file, kGeneratorDialect);
  FamilySet set;
  set.source = file;
  set.name = top.string("name", std::filesystem::path(file).stem().string());
  if (!is_safe_name(set.name)) top.fail("name", set.name, kNameRule);
  set.description = top.string("description", "");
  set.seeds = top.seed_list("seeds", 100000).value_or(std::vector<std::uint64_t>{1, 2, 3, 4, 5});
  set.filters = {"off", "paper", "flockbox"};
  if (const json* v = top.raw("filters")) {
    if (!v->is_array() || v->empty()) top.fail("filters", *v, "must be a non-empty array of safety.filter names");
    set.filters.clear();
    for (const auto& e : *v) {
      if (!e.is_string() || e.get<std::string>().empty()) top.fail("filters", *v, "each must be a safety.filter name");
      if (std::find(set.filters.begin(), set.filters.end(), e.get<std::string>()) != set.filters.end())
        top.fail("filters", *v, "names must be distinct");
      set.filters.push_back(e.get<std::string>());
    }
  }
  json defaults = json::object();
  if (const json* v = top.raw("defaults")) {
    defaults = *v;
    if (!defaults.is_object()) top.fail("defaults", defaults, "must be an object of family keys");
    if (defaults.contains("name")) top.fail("defaults.name", defaults["name"], "a default cannot name a family");
  }
  const json* fams = top.raw("families");
  if (!fams || !fams->is_array() || fams->empty())
    top.fail("families", fams ? *fams : json(), "must be a non-empty array of families");
  top.finish();
  std::set<std::string> names;
  for (std::size_t k = 0; k < fams->size(); ++k) {
    const std::string path = "families[" + std::to_string(k) + "]";
    if (!(*fams)[k].is_object()) top.fail(path, (*fams)[k], "must be an object");
    json merged = defaults;
    merged.merge_patch((*fams)[k]);  // the family's own keys win; objects merge key by key
    FamilyDef f = parse_family(merged, path, file);
    if (!names.insert(f.name).second) top.fail(path + ".name", f.name, "family names must be distinct");
    // The first seed's scenario must load: the loader's rules are the family's rules.
    try {
      (void)load_scenario(family_scenario(f, set.seeds.front()), "generated");
    } catch (const ScenarioError& e) {
      top.fail(path, f.name, "seed " + std::to_string(set.seeds.front()) + " gives a scenario the loader refuses: " + e.what());
    }
    set.families.push_back(std::move(f));
  }
  return set;
}

FamilySet load_families(const std::string& path) {
  // The same bounds as scenario files (size, depth, duplicate keys): scenario/json_input.hpp.
  return parse_families(parse_ordered_json_bounded(read_json_file_text(path, "family file"), path), path);
}

}  // namespace flockbox
