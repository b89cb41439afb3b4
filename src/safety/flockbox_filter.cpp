#include "safety/flockbox_filter.hpp"

#include "safety/braking_envelope.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "safety/zcbf.hpp"

namespace flockbox {
namespace {
constexpr double kSigmaTol = 1e-12;  // gradient units; round-off allowance on surpluses and ‖y‖ ≤ R
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRotateIters = 6;      // bisection steps rotating a kept half-plane normal toward x/‖x‖
constexpr int kPolygonFaces = 32;    // one-sided upper band: inradius cos(π/32) = 0.995 of the band top

// The polygon's fixed, global face normals e_k = (cos 2πk/K, sin 2πk/K), computed once (step 2c).
const std::array<Vec2, kPolygonFaces>& polygon_normals() {
  static const std::array<Vec2, kPolygonFaces> e = [] {
    std::array<Vec2, kPolygonFaces> t;
    for (int k = 0; k < kPolygonFaces; ++k) {
      const double ang = 2.0 * std::numbers::pi * k / kPolygonFaces;
      t[static_cast<std::size_t>(k)] = Vec2(std::cos(ang), std::sin(ang));
    }
    return t;
  }();
  return e;
}

// One agent's shared data (its OwnMeasurement, or the NeighborMessage the partner receives), with its
// backup direction computed once (it enters every lower-band evaluation of the pair).
struct Kin {
  Vec2 g;
  Mat2 M;
  double v;
  double theta;
  Vec2 o;   // o(θ)
  Vec2 ub;  // backup direction sign(v) o(θ) (v = 0: o(θ))
};
Kin make_kin(const Vec2& g, const Mat2& M, double v, double theta, const Vec2& o) {
  return Kin{g, M, v, theta, o, v < 0.0 ? Vec2(-o) : o};
}

// A total order on the shared data: both agents of a pair pick the same "first" agent, so every pair
// quantity is computed by the same expression on the same operands, bit for bit, in both agents.
bool canon_less(const Kin& a, const Kin& b) {
  const double ka[8] = {a.g.x(), a.g.y(), a.v, a.theta, a.M(0, 0), a.M(0, 1), a.M(1, 0), a.M(1, 1)};
  const double kb[8] = {b.g.x(), b.g.y(), b.v, b.theta, b.M(0, 0), b.M(0, 1), b.M(1, 0), b.M(1, 1)};
  return std::lexicographical_compare(ka, ka + 8, kb, kb + 8);
}

bool hess_equal(const Mat2& A, const Mat2& B) {
  const double scale = 1.0 + std::max(A.cwiseAbs().maxCoeff(), B.cwiseAbs().maxCoeff());
  return (A - B).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}

double spectral_norm(const Mat2& M) {
  const double f2 = M.squaredNorm();
  const double det = M.determinant();
  const double s2 = 0.5 * (f2 + std::sqrt(std::max(0.0, f2 * f2 - 4.0 * det * det)));
  return std::sqrt(s2) * (1.0 + 1e-12);
}

// Gradient displacement of an agent per metre moved along the unit vector u: the disk
// {centre(u)} + ρ·B. Affine gradient: exactly ∇²J u (ρ = 0). Curvature model (−A·I ≤ ∇²J ≤ −B·I):
// ∇²J u ∈ disk(−(A+B)/2 · u, (A−B)/2), and so is any average of it along a path with direction u.
struct Model {
  bool affine = true;
  double c_mid = 0.0;  // (A + B)/2
  double rho = 0.0;    // (A − B)/2 (0 for affine)
};

Vec2 centre(const Model& md, const Mat2& M, const Vec2& u) { return md.affine ? Vec2(M * u) : Vec2(-md.c_mid * u); }
/// Support of the displacement disk along e: max ⟨e, Δ∇J⟩ per metre moved along u.
double alpha(const Model& md, const Mat2& M, const Vec2& e, const Vec2& u) { return e.dot(centre(md, M, u)) + md.rho; }
/// ⟨e, centre(o(φ))⟩ = ⟨c_e, o(φ)⟩ for this c_e.
Vec2 alpha_vec(const Model& md, const Mat2& M, const Vec2& e) {
  return md.affine ? Vec2(M.transpose() * e) : Vec2(-md.c_mid * e);
}
/// ‖centre(u) − centre(u')‖ ≤ spread · ‖u − u'‖.
double spread(const Model& md, const Mat2& M) { return md.affine ? spectral_norm(M) : md.c_mid; }

/// Q_k(e) = max(0, α_k(e)) c(v_k): the worst approach along e of k's backup (e oriented so that
/// k approaches when ⟨e, Δ∇J_k⟩ > 0).
double lower_commit(const Model& md, const Kin& k, const Vec2& e, double c) {
  if (c == 0.0) return 0.0;
  return std::max(0.0, alpha(md, k.M, e, k.ub)) * c;
}

// The pair in canonical order: x = ∇J_b − ∇J_a.
struct Pair {
  const Kin* a = nullptr;
  const Kin* b = nullptr;
  Vec2 x = Vec2::Zero();
  double ca = 0.0, cb = 0.0;  // commitments c(v_a), c(v_b)
  Model md;
};

/// Lower half-plane surplus h(e) = ⟨e, x⟩ − 2E − d_r − δ − (Q_a(e) + Q_b(−e)): with measured x (‖x − x_true‖ ≤ 2E)
/// a lower bound of the true surplus (§Robust margins; E = 0: the exact one).
double lower_h(const SafetyParams& p, const Pair& P, const Vec2& e, double* qa_out = nullptr, double* qb_out = nullptr) {
  const double qa = lower_commit(P.md, *P.a, e, P.ca);
  const double qb = lower_commit(P.md, *P.b, Vec2(-e), P.cb);
  if (qa_out) *qa_out = qa;
  if (qb_out) *qb_out = qb;
  return (e.dot(P.x) - 2.0 * p.meas_error - p.d_r - p.band_margin) - (qa + qb);
}

/// Virtual-point certificate of one agent: y − 2·conv(0, D·disk(n, ρ)) inside ‖·‖ ≤ R (convex: two ends).
bool vp_valid(const Vec2& y, const Vec2& n, double rho, double D, double R, double tol) {
  if (!(y.norm() <= R + tol)) return false;
  if (D == 0.0) return true;
  return (y - 2.0 * D * n).norm() + 2.0 * D * rho <= R + tol;
}

/// Largest s ≥ 0 with α1 s dt + α2 (s²/(2b) + s dt) ≤ K (α1, α2, K ≥ 0); +inf if α1 = α2 = 0.
double lower_cap(double a1, double a2, double K, double b, double dt) {
  if (a1 <= 0.0 && a2 <= 0.0) return kInf;
  const double qa = a2 / (2.0 * b);
  const double qb = (a1 + a2) * dt;
  return 2.0 * K / (qb + std::sqrt(qb * qb + 4.0 * qa * K));
}

// Step 2b → 2c: what an agent can bound of a neighbour from a message `age` steps old (§Robust margins).
struct AgeBounds {
  double error;  // ‖x − x̃‖ ≤ error (gradient units): 2E plus L times the neighbour's path since its message
  double cbar;   // the neighbour's commitment now ≤ cbar (m)
};

// Per-neighbour rows, independent of ω.
struct EdgeRows {
  Model md;
  Vec2 e_own = Vec2::Zero();  // lower normal, own frame (approach = ⟨e_own, Δ∇J_i⟩)
  double K_lo = 0.0;          // own lower budget: Q_i + max(h, 0)/2
  std::uint8_t up = 0;        // 0 none, 1 virtual point, 2 direction-agnostic
  Vec2 y_own = Vec2::Zero();  // own virtual point
  double sym_cap = kInf;      // direction-agnostic rows (directional = false, or up = 2): |v'| ≤ sym_cap
  bool one_sided = false;     // step 2b's rows: sym_cap and the polygon faces [face_begin, face_end)
  int face_begin = 0, face_end = 0;
  Vec2 ce = Vec2::Zero();     // ⟨e_own, centre(o(φ))⟩ = ⟨ce, o(φ)⟩
  double spread = 0.0;        // spread(md, ∇²J_i)
};

}  // namespace

FlockboxFilter::FlockboxFilter(const SafetyParams& params) : p_(params) {
  std::ostringstream os;
  if (!(p_.dt > 0.0)) os << "dt=" << p_.dt << " <= 0; ";
  if (!(p_.lipschitz > 0.0)) os << "lipschitz=" << p_.lipschitz << " <= 0; ";
  if (!(p_.brake > 0.0) || !(p_.brake <= -p_.a_min) || !(p_.brake <= p_.a_max)) {
    os << "need 0 < brake <= min(-a_min, a_max), got brake=" << p_.brake << " a_min=" << p_.a_min
       << " a_max=" << p_.a_max << "; ";
  }
  if (!(p_.band_margin > 0.0)) os << "band_margin=" << p_.band_margin << " <= 0; ";
  if (!(p_.kappa > 0.0 && p_.kappa <= 1.0)) os << "kappa=" << p_.kappa << " not in (0, 1]; ";
  if (!(p_.meas_error >= 0.0) || !std::isfinite(p_.meas_error)) os << "meas_error=" << p_.meas_error << " not finite >= 0; ";
  if (!(p_.r - p_.d_r - 2.0 * p_.band_margin - 6.0 * p_.meas_error > 0.0)) {
    os << "r - d_r - 2*band_margin - 6*meas_error = " << p_.r - p_.d_r - 2.0 * p_.band_margin - 6.0 * p_.meas_error
       << " <= 0 (r=" << p_.r << " d_r=" << p_.d_r << " band_margin=" << p_.band_margin << " meas_error=" << p_.meas_error
       << "); ";
  }
  if (!(p_.omega_min <= 0.0 && 0.0 <= p_.omega_max)) {
    os << "need omega_min <= 0 <= omega_max (the backup turns with omega = 0), got omega_min=" << p_.omega_min
       << " omega_max=" << p_.omega_max << "; ";
  }
  if (!(std::abs(p_.curvature_lower) <= p_.lipschitz)) {
    os << "need -lipschitz <= curvature_lower <= lipschitz, got " << p_.curvature_lower << "; ";
  }
  if (!os.str().empty()) throw std::invalid_argument("FlockboxFilter: " + os.str());
  envelope_.emplace(p_.brake, p_.dt);  // once: the rows call it several times per edge
}

// The braking envelope (safety/braking_envelope.hpp); b and dt were validated by the constructor.
double FlockboxFilter::commitment(double v) const { return envelope_->commitment(v); }
double FlockboxFilter::next_cost(double v_next) const { return envelope_->next_cost(v_next); }
double FlockboxFilter::speed_cap(double K) const { return envelope_->speed_cap(K); }

double FlockboxFilter::formation_cap() const {
  // 6E: a pair outside the graph has a measured μ ≥ r; its fresh lower bound one step later loses 2E + 2E + 2E.
  return p_.kappa * (p_.r - p_.d_r - 2.0 * p_.band_margin - 6.0 * p_.meas_error) / (2.0 * p_.lipschitz);
}

double FlockboxFilter::brake_accel(double v) const { return envelope_->brake_accel(v); }

double FlockboxFilter::disk_reach(const Vec2& y, const Vec2& n, double rho, double R) {
  // τ = 2t. For R − τρ ≥ 0: ‖y − τn‖ + τρ ≤ R ⟺ φ(τ) = −qτ² + 2pτ − c0 ≥ 0 with q = ‖n‖² − ρ²,
  // p = ⟨y, n⟩ − Rρ, c0 = ‖y‖² − R² ≤ 0. The left side is convex in τ, so the feasible τ form
  // [0, τ*]: τ* = the smallest positive root of φ (or none), capped by R/ρ.
  const double c0 = std::min(y.squaredNorm() - R * R, 0.0);
  const double q = n.squaredNorm() - rho * rho;
  const double pp = y.dot(n) - R * rho;
  const double disc = pp * pp - q * c0;
  double tau = kInf;
  if (pp < 0.0) {
    if (disc >= 0.0) tau = -c0 / (-pp + std::sqrt(disc));  // = (p + √disc)/q without cancellation
  } else if (q > 0.0) {
    tau = (pp + std::sqrt(disc)) / q;
  }
  if (rho > 0.0) tau = std::min(tau, R / rho);
  return 0.5 * tau;
}

namespace {
// max over the arc from o0 = o(θ) to o1 = o(θ + Δ) (|Δ| < π, Δ ≠ 0) of ⟨c, o(φ)⟩: ‖c‖ if c points into
// the (convex) cone between o0 and o1, else the better end.
double arc_support_fast(const Vec2& c, const Vec2& o0, const Vec2& o1, double dtheta) {
  const double e0 = c.dot(o0), e1 = c.dot(o1);
  const double x0 = o0.x() * c.y() - o0.y() * c.x();  // o0 × c
  const double x1 = c.x() * o1.y() - c.y() * o1.x();  // c × o1
  const bool inside = dtheta > 0.0 ? (x0 >= 0.0 && x1 >= 0.0) : (x0 <= 0.0 && x1 <= 0.0);
  return inside ? std::max({c.norm(), e0, e1}) : std::max(e0, e1);
}
}  // namespace

double FlockboxFilter::arc_support(const Vec2& c, double theta, double dtheta) {
  if (!(std::abs(dtheta) < std::numbers::pi)) return c.norm();
  if (dtheta == 0.0) return c.dot(heading(theta));
  return arc_support_fast(c, heading(theta), heading(theta + dtheta), dtheta);
}

namespace {

// One call of the filter, split along the numbered steps of docs/safety.md §flockbox ("The filter,
// step by step"). Every step reads the shared data of the call and writes the rows / the result.
class FilterCall {
 public:
  // Reused buffers (one set per thread): rows, candidate caps and the next edge memory.
  struct Scratch {
    std::vector<EdgeRows> rows;
    std::vector<double> caps_best, caps_try;  // (2N) per-edge [cap_pos, cap_neg] of the best / tried ω
    std::vector<int> adopted;
    std::vector<FlockboxEdgeMemory> edges;
  };

  FilterCall(const FlockboxFilter& f, const LocalView& view, double v_nom, double omega_nom, FlockboxFilterState& state,
             const FlockboxObstacleInput* obstacles, bool trace_terms, Scratch& scratch)
      : f_(f), p_(f.params()), view_(view), v_nom_(v_nom), omega_nom_(omega_nom), state_(state),
        me_(make_kin(view.self.grad, view.self.hess, view.self.v, view.self.theta, heading(view.self.theta))),
        o0_(me_.o),
        obs_(obstacles), trace_terms_(trace_terms), scratch_(scratch) {}

  FilterResult run() {
    if (!step1_inputs_finite()) return std::move(res_);
    step2_edge_rows();
    step4b_obstacle_rows();
    return step5_choose_command();
  }

 private:
  struct Choice {
    bool ok = false;
    double a = 0.0, omega = 0.0, cost = kInf, lo = 0.0, hi = 0.0, cap_pos = kInf, cap_neg = kInf;
    int bind_pos = -1, bind_neg = -1;
  };

  // Step 1 (defined behaviours): non-finite input → brake with ω = 0.
  bool step1_inputs_finite() {
    const auto& self = view_.self;
    bool finite = self.grad.allFinite() && self.hess.allFinite() && std::isfinite(self.v) && std::isfinite(v_nom_) &&
                  std::isfinite(omega_nom_) && std::isfinite(self.theta);
    for (const auto& nb : view_.neighbors) {
      finite = finite && nb.grad.allFinite() && nb.hess.allFinite() && std::isfinite(nb.v) && nb.rel_pos.allFinite() &&
               std::isfinite(nb.theta);
    }
    if (!finite) {
      res_.nan_input = true;
      res_.status = QpStatus::kInvalidInput;
      res_.a = f_.brake_accel(self.v);
      res_.omega = 0.0;
      return false;
    }
    if (std::abs(self.v) < p_.hold_speed) res_.degenerate_speed = 1;
    return true;
  }

  // Step 2: one row set per current neighbour (agnostic rows, or steps 3–4), and the edge memory.
  void step2_edge_rows() {
    for (int id : state_.adopted) {  // adopted edges that left the view cannot be protected any more
      const bool present = std::any_of(view_.neighbors.begin(), view_.neighbors.end(),
                                       [id](const NeighborMessage& nb) { return nb.id == id; });
      if (!present) ++res_.adopted_lost;
    }
    const std::size_t N = view_.neighbors.size();
    std::vector<int>& adopted_next = scratch_.adopted;
    adopted_next.clear();
    std::vector<FlockboxEdgeMemory>& mem_next = scratch_.edges;
    mem_next.clear();
    rows_.assign(N, EdgeRows{});
    faces_.clear();
    res_.neighbors.resize(N);
    res_.min_h = view_.neighbors.empty() ? 0.0 : kInf;
    const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};
    for (std::size_t j = 0; j < N; ++j) {
      const NeighborMessage& nb = view_.neighbors[j];
      NeighborSafetyTerms& n = res_.neighbors[j];
      // Reporting only (h feeds min_h and the summary; Lf, Lg only the trace rows).
      const Vec2 o_nb = heading(nb.theta);
      const ZcbfTerms t =
          trace_terms_ ? inter_agent_zcbf(view_.self, nb, zp) : inter_agent_zcbf_barrier(view_.self, nb, zp, &o0_, &o_nb);
      n.id = nb.id;
      n.h = t.h;
      n.lf = t.Lf;
      n.lg_a = t.Lg_a;
      n.lg_w = t.Lg_omega;
      n.zcbf_flag = t.flag;
      if (t.flag & (kZcbfCoincident | kZcbfMuZero)) ++res_.coincident;
      res_.min_h = std::min(res_.min_h, t.h);
      // Direction-agnostic surpluses from shared data only: μ (‖a − b‖ = ‖b − a‖ bitwise) and the speeds;
      // with measurement error E lower bounds of the true ones (upper band kept at r − δ − 2E, §Robust margins).
      const double mu = (nb.grad - view_.self.grad).norm();
      const double csum = f_.commitment(view_.self.v) + f_.commitment(nb.v);
      const double E2 = 2.0 * p_.meas_error;
      n.mu = mu;
      n.sigma_lo = (mu - E2 - p_.d_r - p_.band_margin) - p_.lipschitz * csum;
      n.sigma_up = (p_.r - p_.band_margin - E2 - (mu + E2)) - p_.lipschitz * csum;
      const bool was = std::binary_search(state_.adopted.begin(), state_.adopted.end(), nb.id);
      if (p_.one_sided) {
        FlockboxEdgeMemory m;
        m.id = nb.id;
        step2b_one_sided_rows(nb, was, memory_of(nb.id), n, rows_[j], m);
        if (n.adopted) mem_next.push_back(m);
      } else if (!p_.directional) {
        n.adopted = was || !state_.initialized || (p_.adopt_new_edges && n.sigma_up >= 0.0);
        rows_[j].sym_cap = agnostic_cap(n.adopted ? std::min(n.sigma_lo, n.sigma_up) : n.sigma_lo);
      } else {
        const Pair P = pair_with(nb, o_nb);
        const FlockboxEdgeMemory* old = memory_of(nb.id);
        FlockboxEdgeMemory m;
        m.id = nb.id;
        step3_lower_band(P, old, n, rows_[j]);
        m.e_lo = rows_[j].e_own;
        step4_upper_band(P, old, n, rows_[j], m);
        mem_next.push_back(m);
      }
      if (n.adopted) adopted_next.insert(std::lower_bound(adopted_next.begin(), adopted_next.end(), nb.id), nb.id);
      else ++res_.tentative;
    }
    state_.adopted.swap(adopted_next);  // the old vectors stay in the scratch for their capacity
    std::sort(mem_next.begin(), mem_next.end(),
              [](const FlockboxEdgeMemory& x, const FlockboxEdgeMemory& y) { return x.id < y.id; });
    state_.edges.swap(mem_next);
    state_.initialized = true;
  }

  // Agnostic row g(v') ≤ c_i + σ/(2L). The filter drives σ to exactly 0, so round-off leaves σ slightly
  // negative: σ ∈ [−tol, 0) counts as 0 (braking stays feasible); δ absorbs the accumulated round-off.
  double agnostic_cap(double sigma) {
    const double c_i = f_.commitment(view_.self.v);
    if (robust() && sigma < -tol()) {
      // σ is a lower bound: below 0 the truth may still hold (then braking keeps it), so the budget is c_i.
      // Evidence of a broken invariant only past the whole uncertainty 4E.
      if (sigma < -4.0 * p_.meas_error - tol()) ++res_.band_edge;
      return f_.speed_cap(c_i);
    }
    if (sigma < -tol()) {
      ++res_.band_edge;
      return f_.speed_cap(c_i + sigma / (2.0 * p_.lipschitz));
    }
    return f_.speed_cap(c_i + std::max(sigma, 0.0) / (2.0 * p_.lipschitz));
  }

  double tol() const { return std::max(kSigmaTol, p_.roundoff_tol); }
  bool robust() const { return p_.meas_error > 0.0 || p_.one_sided; }

  // Step 2b (§Robust margins, "One-sided rows"): messages may be old or lost, so the two agents of a pair
  // no longer share data. Each agent bounds the true agnostic surpluses from below with what it knows:
  // j's last message is `age` steps old, so j moved at most D_j and its speed is at most v̄_j (the
  // formation cap and the acceleration box bound both). Row g(v') ≤ c_i + max(σ_lb, 0)/(2L): the two
  // rows sum to at most L(c_i + c_j) + σ_true, which is the exact proof's step. Nothing heard: σ_lb = −∞.
  void step2b_one_sided_rows(const NeighborMessage& nb, bool was, const FlockboxEdgeMemory* old, NeighborSafetyTerms& n,
                             EdgeRows& w, FlockboxEdgeMemory& m) {
    const double L = p_.lipschitz;
    const double c_i = f_.commitment(view_.self.v);
    n.adopted = was || !state_.initialized;  // initial edges only: adoption later cannot be agreed on
    double s_lo = -kInf, s_up = -kInf;
    AgeBounds age{kInf, kInf};  // nothing heard: no bound (the rows then give no budget)
    if (nb.age != NeighborMessage::kNever) {
      const double V = f_.speed_cap(f_.formation_cap());
      const double acc = std::max(p_.a_max, -p_.a_min) * p_.dt;
      const double v0 = std::abs(nb.v);
      double D = 0.0;  // Σ_{k=1..age} min(V, |v_j| + k·acc)·dt: j's path since the message
      const int steps = std::max(0, nb.age);
      for (int k = 1; k <= steps; ++k) {
        const double vk = std::min(V, v0 + k * acc);
        if (vk >= V) {
          D += (steps - k + 1) * V * p_.dt;
          break;
        }
        D += vk * p_.dt;
      }
      const double vbar = std::min(std::max(V, v0), v0 + steps * acc);
      const double E2 = 2.0 * p_.meas_error;
      const double csum = c_i + f_.commitment(vbar);
      age = AgeBounds{E2 + L * D, f_.commitment(vbar)};
      s_lo = (n.mu - E2 - L * D - p_.d_r - p_.band_margin) - L * csum;
      s_up = (p_.r - p_.band_margin - E2 - (n.mu + E2 + L * D)) - L * csum;
    }
    n.sigma_lo = s_lo;
    n.sigma_up = s_up;
    // s_up is reported only: the upper band is held by the polygon faces (step 2c), which let a pair close in.
    w.up = 0;
    w.one_sided = true;
    w.face_begin = w.face_end = static_cast<int>(faces_.size());
    if (p_.bearing_lower && nb.age != NeighborMessage::kNever) {  // every edge: the bearing row (step 2d)
      step2d_bearing_row(nb, age, n, w);
      if (n.adopted) step2c_polygon_faces(nb, age, w);
      return;
    }
    if (!n.adopted || nb.age == NeighborMessage::kNever) {  // a later edge: the agnostic lower row
      w.sym_cap = f_.speed_cap(c_i + std::max(s_lo, 0.0) / (2.0 * L));
      return;
    }
    // An initial edge: the lower band on the half-plane fixed at the first call (the set-up exchange gives
    // both agents the same x̃(0), and x̃_j = −x̃_i exactly), the upper band on the polygon (step 2c).
    const Vec2 xt = nb.grad - view_.self.grad;
    const double mu0 = xt.norm();
    m.e_lo = old ? old->e_lo : (mu0 > 0.0 ? Vec2(xt / mu0) : Vec2(1.0, 0.0));
    step2c_polygon_faces(nb, age, w);
    const Vec2& e = m.e_lo;
    const double q_i = c_i == 0.0 ? 0.0 : std::max(0.0, alpha(w.md, view_.self.hess, e, me_.ub)) * c_i;
    const double h = (e.dot(xt) - age.error - p_.d_r - p_.band_margin) - q_i - L * age.cbar;
    n.h_dir = h;
    if (h < 2.0 * L * f_.formation_cap())
      faces_.push_back(FaceRow{alpha_vec(w.md, view_.self.hess, e), w.md.rho, q_i + 0.5 * std::max(h, 0.0)});
    w.face_end = static_cast<int>(faces_.size());
  }

  // The rows' gradient model: affine (quadratic fields), or the curvature model from L and the lower
  // curvature bound (mid-curvature c_mid and radius ρ).
  Model gradient_model(bool affine) const {
    const double L = p_.lipschitz;
    return affine ? Model{true, 0.0, 0.0} : Model{false, 0.5 * (L + p_.curvature_lower), 0.5 * (L - p_.curvature_lower)};
  }

  // Step 2d (§"Bearing rows"): the lower band without agreement. The common half-plane is the true bearing
  // x̂(t_k), which neither agent knows: i's own estimate ê = x̃/μ̃ is within the chord 2·err/μ̃ of it (err =
  // ‖x − x̃‖ ≤ 2E + L·D_j), so i's approach along x̂ is at most its approach along ê plus that chord times
  // L per metre. The commitments are direction-free (Q = L·c), so re-aligning with the bearing each step keeps
  // h = μ − d_r − δ − L(c_i + c_j) ≥ 0; i's lower bound of it uses j's c̄_j. The two rows sum as in step 2b.
  void step2d_bearing_row(const NeighborMessage& nb, const AgeBounds& age, NeighborSafetyTerms& n, EdgeRows& w) {
    const double L = p_.lipschitz;
    const Model md = gradient_model(p_.affine_gradient);
    w.md = md;
    const Vec2 xt = nb.grad - view_.self.grad;
    const double mu = xt.norm();
    const double c_i = f_.commitment(view_.self.v);
    const double q_i = L * c_i;
    const double h = (mu - age.error - p_.d_r - p_.band_margin) - q_i - L * age.cbar;
    n.h_dir = h;
    if (!(mu > age.error)) {  // the bearing is unknown: the agnostic row with no budget beyond braking
      w.sym_cap = std::min(w.sym_cap, f_.speed_cap(c_i));
      return;
    }
    const double cone = std::min(2.0, 2.0 * age.error / mu) * L;
    const double reserve = 2.0 * L * f_.commitment(p_.bearing_reserve_speed);
    faces_.push_back(FaceRow{alpha_vec(md, view_.self.hess, Vec2(xt / mu)), md.rho, q_i + 0.5 * std::max(h, 0.0), cone,
                             q_i + 0.5 * std::max(h - reserve, 0.0)});
    w.face_end = static_cast<int>(faces_.size());
  }

  // Step 2c (§Robust margins, "Polygon faces"): the upper band of an initial edge under an imperfect radio.
  // μ ≤ R' = r − δ − 2E follows from x inside the regular K-gon of inradius ρ = R' cos(π/K) with fixed,
  // global normals e_k — fixed normals need no agreement and do not drift. Each face is a half-plane
  // certificate h_k = ρ − ⟨e_k, x⟩ − Q_i − Q_j ≥ 0 with the lower band's row; i bounds h_k from below with
  // j's age bounds (‖x − x̃‖ ≤ 2E + L·D_j, Q_j ≤ L c(v̄_j)). Closing motion is never limited.
  void step2c_polygon_faces(const NeighborMessage& nb, const AgeBounds& age, EdgeRows& w) {
    constexpr int K = kPolygonFaces;
    const double L = p_.lipschitz;
    const Model md = gradient_model(p_.affine_gradient);
    w.md = md;
    w.spread = spread(md, view_.self.hess);
    const double rho = (p_.r - p_.band_margin - 2.0 * p_.meas_error) * std::cos(std::numbers::pi / K);
    const double c_i = f_.commitment(view_.self.v);
    const double skip = 2.0 * L * f_.formation_cap();  // K ≥ L·C: the face cannot bind under the formation cap
    const Vec2 xt = nb.grad - view_.self.grad;
    const Vec2 cen = centre(md, view_.self.hess, me_.ub);  // α(e) = ⟨e, cen⟩ + ρ for every face
    for (const Vec2& e : polygon_normals()) {
      const Vec2 e_own = -e;  // i approaches the face when ⟨−e_k, Δ∇J_i⟩ > 0
      const double q_i = c_i == 0.0 ? 0.0 : std::max(0.0, e_own.dot(cen) + md.rho) * c_i;
      const double h = rho - (e.dot(xt) + age.error) - q_i - L * age.cbar;
      if (h >= skip) continue;
      faces_.push_back(FaceRow{alpha_vec(md, view_.self.hess, e_own), md.rho, q_i + 0.5 * std::max(h, 0.0)});
    }
    w.face_end = static_cast<int>(faces_.size());
  }

  // The virtual-point disk radius of the rows: R, or ‖y‖ when round-off (≤ tol) put y just outside
  // (then ‖y‖ must not grow: the lower band's h' ≥ h in that regime, mirrored).
  double upper_radius(const Vec2& y) const {
    const double R = check_radius();
    const double ny = y.norm();
    return ny > R && ny <= R + tol() ? ny : R;
  }

  // The virtual points are tested against r − δ − 4E: the true point is within 2E of the measured one
  // (its anchor and its tracking use measured gradients), and the true band top is r − δ − 2E, so that a
  // kept edge stays in the measured graph (μ_measured ≤ μ + 2E < r).
  double check_radius() const { return p_.r - p_.band_margin - 4.0 * p_.meas_error; }

  const FlockboxEdgeMemory* memory_of(int id) const {
    auto it = std::lower_bound(state_.edges.begin(), state_.edges.end(), id,
                               [](const FlockboxEdgeMemory& m, int k) { return m.id < k; });
    return it != state_.edges.end() && it->id == id ? &*it : nullptr;
  }

  // Bitwise agreement: the pair in canonical order, with its displacement model (assumption 7).
  Pair pair_with(const NeighborMessage& nb, const Vec2& o_nb) {
    other_ = make_kin(nb.grad, nb.hess, nb.v, nb.theta, o_nb);
    self_a_ = !canon_less(other_, me_);
    Pair P;
    P.a = self_a_ ? &me_ : &other_;
    P.b = self_a_ ? &other_ : &me_;
    P.x = P.b->g - P.a->g;
    P.ca = f_.commitment(P.a->v);
    P.cb = f_.commitment(P.b->v);
    const bool mismatch = p_.affine_gradient && !hess_equal(P.a->M, P.b->M);
    if (mismatch) ++res_.hessian_mismatch;
    P.md = gradient_model(p_.affine_gradient && !mismatch);
    return P;
  }

  // Step 3 (lower band, "a shared half-plane"): the choice of e and the own budget K_i = Q_i + max(h, 0)/2.
  void step3_lower_band(const Pair& P, const FlockboxEdgeMemory* old, NeighborSafetyTerms& n, EdgeRows& w) {
    w.md = P.md;
    if (!P.md.affine) n.cert |= kCertCurvatureModel;
    // Prefer the fresh x/‖x‖; else rotate the kept normal toward it as far as the certificate stays valid
    // (bisection). The memory holds e in the agent's own frame (the canonical order can change from step to
    // step); the two agents' copies are exact negations, so both recover the same canonical e.
    const double tl = tol();
    const Vec2 e_kept = old ? (self_a_ ? old->e_lo : Vec2(-old->e_lo)) : Vec2(1.0, 0.0);
    const double mu_c = P.x.norm();
    const Vec2 e_fresh = mu_c > 0.0 ? Vec2(P.x / mu_c) : e_kept;
    Vec2 e = e_fresh;
    double h = lower_h(p_, P, e);
    if (old && !(h >= -tl)) {
      const double h_s = lower_h(p_, P, e_kept);
      if (h_s >= -tl) {
        const double phi_s = std::atan2(e_kept.y(), e_kept.x());
        const double dphi = wrap_angle(std::atan2(e_fresh.y(), e_fresh.x()) - phi_s);
        double lo = 0.0, hi = 1.0;
        for (int k = 0; k < kRotateIters; ++k) {
          const double mid = 0.5 * (lo + hi);
          if (lower_h(p_, P, heading(phi_s + mid * dphi)) >= -tl) lo = mid;
          else hi = mid;
        }
        e = lo == 0.0 ? e_kept : heading(phi_s + lo * dphi);
      } else if (h_s > h || robust()) {
        e = e_kept;  // robust: only the kept e is known valid (by preservation of the true surplus)
      }
      if (e != e_fresh) n.cert |= kCertLowerKept;
    }
    double qa = 0.0, qb = 0.0;
    h = lower_h(p_, P, e, &qa, &qb);
    const double q_self = self_a_ ? qa : qb;
    n.h_dir = h;
    w.e_own = self_a_ ? e : Vec2(-e);
    w.ce = alpha_vec(P.md, view_.self.hess, w.e_own);
    w.spread = spread(P.md, view_.self.hess);
    if (h >= -tl) {
      w.K_lo = q_self + 0.5 * std::max(h, 0.0);
    } else if (robust() && h >= -4.0 * p_.meas_error - tl) {
      w.K_lo = q_self;  // a lower bound below 0: the truth may hold; braking keeps it, nothing more
    } else {  // invariant broken (assumptions violated): no approach at all, separation allowed
      ++res_.band_edge;
      w.K_lo = std::max(0.0, q_self + 0.5 * h);
    }
  }

  // Step 4 (upper band, "virtual points"): fresh anchoring (shared test, two splits u: y_a = x + u,
  // ŷ_b = x − u), else the tracked point, else the agnostic row; adoption.
  void step4_upper_band(const Pair& P, const FlockboxEdgeMemory* old, NeighborSafetyTerms& n, EdgeRows& w,
                        FlockboxEdgeMemory& m) {
    const double R = check_radius();
    const Vec2 na = centre(P.md, P.a->M, P.a->ub);
    const Vec2 nbv = centre(P.md, P.b->M, P.b->ub);
    const Vec2 splits[2] = {Vec2::Zero(), Vec2(P.ca * na + P.cb * nbv)};
    int fresh = -1;
    const std::uint8_t up_prev = old ? old->up : 0;
    // New edges are adopted only when adopt_new_edges; an edge kept since the first call stays kept.
    const bool may_adopt = p_.adopt_new_edges || !state_.initialized || up_prev != 0;
    for (int k = 0; k < 2 && fresh < 0 && may_adopt; ++k) {
      const Vec2& u = splits[k];
      // Strict (double round-off only): a fresh anchor must satisfy C_i itself, not within the allowance.
      if (vp_valid(P.x + u, na, P.md.rho, P.ca, R, kSigmaTol) && vp_valid(u - P.x, nbv, P.md.rho, P.cb, R, kSigmaTol))
        fresh = k;
    }
    bool anchor = false;
    Vec2 u_anchor = Vec2::Zero();
    if (fresh >= 0) {
      m.up = 1;
      anchor = true;
      u_anchor = splits[fresh];
    } else if (up_prev == 1) {
      m.up = 1;
      n.cert |= kCertUpperTracked;
    } else if (up_prev == 2 || (may_adopt && n.sigma_up >= 0.0)) {
      m.up = 2;
    } else if (!state_.initialized) {  // initial edge outside [., r − δ]: assumption 5 broken
      m.up = 1;
      anchor = true;
    } else {
      m.up = 0;
    }
    if (m.up == 1) {
      if (anchor) {
        m.y_anchor = self_a_ ? Vec2(P.x + u_anchor) : Vec2(u_anchor - P.x);
        m.g_anchor = view_.self.grad;
      } else {
        m.y_anchor = old->y_anchor;
        m.g_anchor = old->g_anchor;
      }
      w.y_own = m.y_anchor - 2.0 * (view_.self.grad - m.g_anchor);
      n.vp_slack = R - w.y_own.norm();
      if (n.vp_slack < -4.0 * p_.meas_error - tol()) ++res_.band_edge;  // past the uncertainty: truth broken
    } else if (m.up == 2) {
      n.cert |= kCertUpperAgnostic;
      w.sym_cap = agnostic_cap(n.sigma_up);
    }
    w.up = m.up;
    n.adopted = m.up != 0;
  }

  // Step 4b (obstacle half-planes, static convex obstacles): the certificate h(n) = ⟨p, n⟩ − c − Q(n) ≥ 0,
  // Q(n) = max(0, ⟨−n, u_b⟩) c(v), gives a surface slack ≥ 0 (the obstacle lies behind its supporting line).
  // Fresh half-plane at the sensed closest point when valid, else the kept one (valid by preservation).
  // Row: the lower band's with the agent alone, K = Q + max(h, 0).
  void step4b_obstacle_rows() {
    obs_rows_.clear();
    if (!obs_) return;
    const Vec2& ub = me_.ub;
    const double c_v = f_.commitment(view_.self.v);
    const Vec2& p = obs_->position;
    auto Q = [&](const Vec2& n) { return c_v == 0.0 ? 0.0 : std::max(0.0, -n.dot(ub)) * c_v; };
    std::vector<FlockboxObstacleMemory> next;
    next.reserve(obs_->sensed.size());
    for (const SensedObstacle& ob : obs_->sensed) {
      FlockboxObstacleMemory m;
      m.id = ob.id;
      const Vec2 away = p - ob.closest_point;
      const double d = away.norm();
      m.n = d > 0.0 ? Vec2(away / d) : Vec2(1.0, 0.0);
      m.c = p.dot(m.n) - (ob.distance - obs_->margin);
      double h = (ob.distance - obs_->margin) - Q(m.n);
      const auto it = std::lower_bound(state_.obstacles.begin(), state_.obstacles.end(), ob.id,
                                       [](const FlockboxObstacleMemory& x, int k) { return x.id < k; });
      if (!(h >= -tol()) && it != state_.obstacles.end() && it->id == ob.id) {
        const double h_kept = p.dot(it->n) - it->c - Q(it->n);
        if (h_kept > h) {
          m = *it;
          h = h_kept;
        }
      }
      if (!(h >= -tol())) ++res_.band_edge;  // assumptions broken (a push): no approach, leaving allowed
      obs_rows_.push_back(ObstacleRow{Vec2(-m.n), h >= -tol() ? Q(m.n) + std::max(h, 0.0) : std::max(0.0, Q(m.n) + h)});
      next.insert(std::lower_bound(next.begin(), next.end(), m.id,
                                   [](const FlockboxObstacleMemory& x, int k) { return x.id < k; }),
                  m);
    }
    state_.obstacles = std::move(next);
  }

  // The lower-band row shape, shared by edges and obstacles: approach rate ⟨ce, u⟩ + ρ per metre along u,
  // over the step's arc and for the new backup; caps on v' > 0 (s = 0) and v' < 0 (s = 1).
  double halfplane_cap(const Vec2& ce, double rho, double K, int s, double dth, const Vec2& o0, const Vec2& o1) const {
    double as, ab;
    approach_rates(ce, rho, s, dth, o0, o1, as, ab);
    return lower_cap(std::max(0.0, as), std::max(0.0, ab), K, p_.brake, p_.dt);
  }

  // Approach per metre along a half-plane (covector ce, spread rho) on side s: `as` over this step's arc of
  // headings θ → θ', `ab` of the backup along the heading after it.
  void approach_rates(const Vec2& ce, double rho, int s, double dth, const Vec2& o0, const Vec2& o1, double& as,
                      double& ab) const {
    const bool wide = !(std::abs(dth) < std::numbers::pi);
    const Vec2 u1 = s == 0 ? o1 : Vec2(-o1);
    ab = ce.dot(u1) + rho;
    const Vec2 cs = (s == 0 ? 1.0 : -1.0) * ce;
    const double arc = wide ? cs.norm() : arc_support_fast(cs, o0, o1, dth);
    as = dth == 0.0 ? ab : std::max(ab, arc + rho);
  }

  // Step 2d's row (§"Bearing rows"): the approach along the true bearing is at most the approach along the
  // agent's own estimate plus the cone, and never more than L per metre; the backup's approach is bounded
  // direction-free by L, so that re-aligning the half-plane with the bearing each step cannot lower h.
  double bearing_cap(const Vec2& ce, double rho, double K, double K_near, double cone, int s, double dth, const Vec2& o0,
                     const Vec2& o1) const {
    double as, ab;
    approach_rates(ce, rho, s, dth, o0, o1, as, ab);
    const double approach = std::min(p_.lipschitz, as + cone);
    return lower_cap(std::max(0.0, approach), p_.lipschitz, approach > 0.0 ? K_near : K, p_.brake, p_.dt);
  }

  // One edge's caps on v' > 0 and on −v' (v' < 0) at the turn θ → θ' = θ + ω dt ("Exactness": every row
  // is an interval in v' once ω is fixed).
  // chord = 2|sin(Δθ/2)|: conv(arc of headings) ⊂ disk(o(θ'), chord).
  void edge_caps_at_turn(const EdgeRows& w, double dth, double chord, const Vec2& o0, const Vec2& o1, double cap[2]) const {
    cap[0] = cap[1] = w.sym_cap;
    if (w.one_sided) {
      for (int f = w.face_begin; f < w.face_end; ++f)
        for (int s = 0; s < 2; ++s) {
          const FaceRow& r = faces_[f];
          cap[s] = std::min(cap[s], r.cone >= 0.0 ? bearing_cap(r.ce, r.rho, r.K, r.K_near, r.cone, s, dth, o0, o1) : halfplane_cap(r.ce, r.rho, r.K, s, dth, o0, o1));
        }
      return;
    }
    if (!p_.directional) return;
    const Mat2& M = view_.self.hess;
    for (int s = 0; s < 2; ++s) {
      const Vec2 u1 = s == 0 ? o1 : Vec2(-o1);
      // Lower: this step's approach (any heading on the arc θ → θ', any length ≤ |v'| dt) + new Q.
      cap[s] = std::min(cap[s], halfplane_cap(w.ce, w.md.rho, w.K_lo, s, dth, o0, o1));
      if (w.up == 1) {
        // Upper: y − 2(step set + new backup set) inside the disk; the turn widens the step disk.
        const double rho = w.md.rho + chord * w.spread;
        const double T = FlockboxFilter::disk_reach(w.y_own, centre(w.md, M, u1), rho, upper_radius(w.y_own));
        double vp_cap = f_.speed_cap(T);
        // Robust: the measured test may fail while the true certificate holds; the backup (ω = 0, same
        // side, g(v') ≤ c(v)) keeps the true one by the previous step's row (§Robust margins).
        if (robust() && dth == 0.0 && (s == 0 ? view_.self.v > 0.0 : view_.self.v < 0.0))
          vp_cap = std::max(vp_cap, f_.speed_cap(f_.commitment(view_.self.v)));
        cap[s] = std::min(cap[s], vp_cap);
      }
    }
  }

  // All rows at one turn rate: the interval v' ∈ [−cap_neg, cap_pos] ∩ box and the admissible a closest to a_nom.
  // caps non-null: receives each edge's [cap_pos, cap_neg] (2N).
  Choice rows_at_turn(double omega, double* caps) {
    Choice c;
    c.omega = omega;
    c.cap_pos = c.cap_neg = f_.speed_cap(f_.formation_cap());
    if (obs_) c.cap_pos = c.cap_neg = std::min(c.cap_pos, f_.speed_cap(obs_->sensing_range - obs_->margin));
    const double dth = omega * p_.dt;
    const Vec2& o0 = o0_;
    const Vec2 o1 = heading(view_.self.theta + dth);
    const double chord = 2.0 * std::abs(std::sin(0.5 * dth));
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      double cap[2];
      edge_caps_at_turn(rows_[j], dth, chord, o0, o1, cap);
      if (caps) {
        caps[2 * j] = cap[0];
        caps[2 * j + 1] = cap[1];
      }
      if (cap[0] < c.cap_pos) {
        c.cap_pos = cap[0];
        c.bind_pos = static_cast<int>(j);
      }
      if (cap[1] < c.cap_neg) {
        c.cap_neg = cap[1];
        c.bind_neg = static_cast<int>(j);
      }
    }
    for (std::size_t k = 0; k < obs_rows_.size(); ++k) {  // obstacles bind as index N + k
      const int id = static_cast<int>(rows_.size() + k);
      const double cp = halfplane_cap(obs_rows_[k].ce, 0.0, obs_rows_[k].K, 0, dth, o0, o1);
      const double cn = halfplane_cap(obs_rows_[k].ce, 0.0, obs_rows_[k].K, 1, dth, o0, o1);
      if (cp < c.cap_pos) {
        c.cap_pos = cp;
        c.bind_pos = id;
      }
      if (cn < c.cap_neg) {
        c.cap_neg = cn;
        c.bind_neg = id;
      }
    }
    const double v = view_.self.v;
    c.lo = std::max(p_.a_min, (-c.cap_neg - v) / p_.dt);
    c.hi = std::min(p_.a_max, (c.cap_pos - v) / p_.dt);
    if (c.cap_pos < 0.0 || c.cap_neg < 0.0 || c.lo > c.hi) return c;
    c.ok = true;
    const double a_nom = p_.k_a * (v_nom_ - v);
    c.a = std::clamp(a_nom, c.lo, c.hi);
    c.cost = (c.a - a_nom) * (c.a - a_nom) + (omega - omega_nom_) * (omega - omega_nom_);
    return c;
  }

  // Step 5 ("The QP"): ω = clamp(ω_nom) first; if an edge row clips a_nom (or nothing is admissible), the
  // steering search over [ω_min, ω_max] and the gentler turns {¾, ½, ¼, 0}·ω; the least ‖u − u_nom‖² wins.
  FilterResult step5_choose_command() {
    const double a_nom = p_.k_a * (v_nom_ - view_.self.v);
    const double omega_c = std::clamp(omega_nom_, p_.omega_min, p_.omega_max);
    std::vector<double>& caps_best = scratch_.caps_best;
    std::vector<double>& caps_try = scratch_.caps_try;
    caps_best.resize(2 * rows_.size());
    caps_try.resize(2 * rows_.size());
    Choice best = rows_at_turn(omega_c, caps_best.data());
    const bool edge_clipped = best.ok && ((a_nom > best.hi && best.hi < p_.a_max && best.bind_pos >= 0) ||
                                          (a_nom < best.lo && best.lo > p_.a_min && best.bind_neg >= 0));
    auto consider = [&](double omega) {
      // cost = (a − a_nom)² + (ω − ω_nom)² ≥ (ω − ω_nom)² (also in floating point): a turn that far from
      // ω_nom cannot beat the best, so it is not evaluated (the same choice, fewer row evaluations).
      if (best.ok && (omega - omega_nom_) * (omega - omega_nom_) >= best.cost) return;
      const Choice c = rows_at_turn(omega, caps_try.data());
      if (c.ok && (!best.ok || c.cost < best.cost)) {
        best = c;
        caps_best.swap(caps_try);
      }
    };
    if (p_.directional && p_.steer_search && (!best.ok || edge_clipped)) {
      // The rows hold for any ω of the box (θ' enters them exactly): a grid keeps the certificate.
      const int M = std::max(2, p_.steer_candidates);
      for (int k = 0; k < M; ++k) consider(p_.omega_min + (p_.omega_max - p_.omega_min) * (static_cast<double>(k) / (M - 1)));
    }
    if (p_.directional && omega_c != 0.0 && (!best.ok || edge_clipped)) {
      for (int k = 3; k >= 0; --k) consider(omega_c * (0.25 * k));  // ω = 0 always contains braking
    }
    if (!best.ok) return step6_brake();
    // The winner's caps were kept when it was evaluated (rows_at_turn is a function of ω alone).
    fill_caps(caps_best);
    res_.a = best.a;
    res_.omega = best.omega;
    res_.omega_changed = best.omega != omega_c;
    report_binding(best, a_nom);
    return std::move(res_);
  }

  // Step 6 ("Feasibility"): reached only when an invariant was already violated (assumptions broken):
  // brake with ω = 0, the best available choice for every row at once.
  FilterResult step6_brake() {
    std::vector<double>& caps = scratch_.caps_try;
    caps.resize(2 * rows_.size());
    rows_at_turn(0.0, caps.data());
    fill_caps(caps);
    res_.infeasible = true;
    res_.status = QpStatus::kInfeasible;
    res_.a = f_.brake_accel(view_.self.v);
    res_.omega = 0.0;
    return std::move(res_);
  }

  void fill_caps(const std::vector<double>& caps) {
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      res_.neighbors[j].cap_pos = caps[2 * j];
      res_.neighbors[j].cap_neg = caps[2 * j + 1];
    }
  }

  // Diagnostics: the binding rows, and Lemma lemma:equil's conflict (a band row holds the agent at v ≈ 0).
  void report_binding(const Choice& best, double a_nom) {
    const double v1 = view_.self.v + res_.a * p_.dt;
    const bool pos_side = v1 > 0.0 || (v1 == 0.0 && v_nom_ >= 0.0);
    for (auto& n : res_.neighbors) n.v_cap = pos_side ? n.cap_pos : n.cap_neg;
    const bool clip_hi = a_nom > best.hi && best.hi < p_.a_max;
    const bool clip_lo = a_nom < best.lo && best.lo > p_.a_min;
    if (!clip_hi && !clip_lo) return;
    res_.active_rows = 1;
    const int binding = clip_hi ? best.bind_pos : best.bind_neg;
    if (binding < 0) return;
    if (binding >= static_cast<int>(res_.neighbors.size())) {  // an obstacle row
      ++res_.obstacle_bound;
      return;
    }
    const double tight = clip_hi ? best.cap_pos : best.cap_neg;
    res_.active_rows = 0;
    for (auto& n : res_.neighbors) {
      const double cap = clip_hi ? n.cap_pos : n.cap_neg;
      n.active = cap <= tight * (1.0 + 1e-12) + 1e-15;
      res_.active_rows += n.active ? 1 : 0;
    }
    res_.band_conflict = tight <= p_.hold_speed && std::abs(v_nom_) > p_.hold_speed;
  }

  const FlockboxFilter& f_;
  const SafetyParams& p_;
  const LocalView& view_;
  const double v_nom_, omega_nom_;
  FlockboxFilterState& state_;
  const Kin me_;
  const Vec2 o0_;  // o(θ_i)
  Kin other_{};
  bool self_a_ = true;
  struct ObstacleRow {
    Vec2 ce;   // −n: approach per metre is ⟨ce, u⟩
    double K;  // budget Q + max(h, 0)
  };
  const FlockboxObstacleInput* obs_ = nullptr;
  const bool trace_terms_;
  Scratch& scratch_;
  std::vector<EdgeRows>& rows_ = scratch_.rows;
  std::vector<ObstacleRow> obs_rows_;
  struct FaceRow {
    Vec2 ce;     // approach per metre along u is ⟨ce, u⟩ + rho
    double rho;
    double K;    // budget Q_i + max(h_lb, 0)/2
    double cone = -1.0;  // ≥ 0: a bearing row (step 2d): this step's approach + cone, the backup's approach L
    double K_near = 0.0; // bearing row: the budget of a move that approaches (K less the reserve)
  };
  std::vector<FaceRow> faces_;  // step 2c, all edges of the call
  FilterResult res_;
};

}  // namespace

FilterResult FlockboxFilter::filter(const LocalView& view, double v_nom, double omega_nom, FlockboxFilterState& state,
                                    const FlockboxObstacleInput* obstacles, bool trace_terms) const {
  thread_local FilterCall::Scratch scratch;  // the per-agent stages may run on several threads
  return FilterCall(*this, view, v_nom, omega_nom, state, obstacles, trace_terms, scratch).run();
}

}  // namespace flockbox
