#include "safety/fast_cbf_qp_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flockbox {
namespace {

// Upper-triangular 2×2 least-squares model ½‖R u − t‖², R = [[a11, a12], [0, a22]].
struct Model2 {
  double a11 = 1.0, a12 = 0.0, a22 = 1.0, t1 = 0.0, t2 = 0.0;

  // Appends the least-squares row [h1, h2] u ≈ y (two Givens rotations).
  void add_row(double h1, double h2, double y) {
    if (h1 != 0.0) {
      const double h = std::hypot(a11, h1), c = a11 / h, s = h1 / h;
      const double n12 = c * a12 + s * h2, w2 = -s * a12 + c * h2;
      const double nt1 = c * t1 + s * y, wy = -s * t1 + c * y;
      a11 = h;
      a12 = n12;
      t1 = nt1;
      h2 = w2;
      y = wy;
    }
    if (h2 != 0.0) {
      const double h = std::hypot(a22, h2), c = a22 / h, s = h2 / h;
      t2 = c * t2 + s * y;
      a22 = h;
    }
  }

  // Exact minimiser over lo ≤ u ≤ hi: interior point, else the edge point satisfying KKT.
  Vec2 box_min(const Vec2& lo, const Vec2& hi) const {
    const double u2 = t2 / a22, u1 = (t1 - a12 * u2) / a11;
    if (u1 >= lo.x() && u1 <= hi.x() && u2 >= lo.y() && u2 <= hi.y()) return {u1, u2};
    Vec2 best = Vec2::Zero();
    double best_v = std::numeric_limits<double>::infinity();
    const double den = a12 * a12 + a22 * a22;
    for (int e = 0; e < 4; ++e) {
      const bool at_lo = (e % 2 == 0);
      Vec2 u;
      double gk;
      if (e < 2) {  // u1 fixed
        u.x() = at_lo ? lo.x() : hi.x();
        u.y() = std::clamp((a12 * (t1 - a11 * u.x()) + a22 * t2) / den, lo.y(), hi.y());
        gk = a11 * (a11 * u.x() + a12 * u.y() - t1);
      } else {  // u2 fixed
        u.y() = at_lo ? lo.y() : hi.y();
        u.x() = std::clamp((t1 - a12 * u.y()) / a11, lo.x(), hi.x());
        gk = a12 * (a11 * u.x() + a12 * u.y() - t1) + a22 * (a22 * u.y() - t2);
      }
      const double v = at_lo ? std::max(0.0, -gk) : std::max(0.0, gk);
      if (v < best_v) {
        best_v = v;
        best = u;
        if (v == 0.0) break;
      }
    }
    return best;
  }
};

}  // namespace

double FastCbfQpSolver::phi(const Vec2& u, const Vec2& u_nom, int n) const {
  double f = 0.5 * (u - u_nom).squaredNorm();
  for (int j = 0; j < n; ++j) {
    const double r = -bh_[j] - gh_[j][0] * u.x() - gh_[j][1] * u.y();
    if (r > 0.0) f += 0.5 * r * r;
  }
  return f;
}

QpStatus FastCbfQpSolver::delegate(const CbfQpProblem& p, CbfQpSolution& out) {
  ++delegated_;
  return dual_.solve_cbf(p, out);
}

QpStatus FastCbfQpSolver::solve(const CbfQpProblem& p, CbfQpSolution& out) {
  if (!cbf_qp_input_valid(p)) {
    out = cbf_qp_invalid_solution(p);
    return out.status;
  }
  const int n = static_cast<int>(p.rows.size());
  for (int j = 0; j < n; ++j) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    if (!(r.alpha > 0.0) || r.gamma_max > 0.0 || r.gamma_ref < 0.0) return delegate(p, out);
    gh_[j][0] = r.g.x() / r.alpha;
    gh_[j][1] = r.g.y() / r.alpha;
    bh_[j] = r.c / r.alpha + r.gamma_ref;
    if (!(std::abs(gh_[j][0]) <= 1e7 && std::abs(gh_[j][1]) <= 1e7 && std::isfinite(bh_[j]))) return delegate(p, out);
  }
  const Vec2 lo = p.lo, hi = p.hi, un = p.u_nom;
  Vec2 u = un.cwiseMax(lo).cwiseMin(hi);
  int it = 0;
  bool done = false;
  while (!done) {
    if (++it > max_iterations) return delegate(p, out);
    Model2 m;
    m.t1 = un.x();
    m.t2 = un.y();
    Vec2 grad = u - un;
    Vec2 scale = grad.cwiseAbs();
    for (int j = 0; j < n; ++j) {
      const double r = -bh_[j] - gh_[j][0] * u.x() - gh_[j][1] * u.y();
      if (r > 0.0) {
        grad.x() -= r * gh_[j][0];
        grad.y() -= r * gh_[j][1];
        scale.x() += std::abs(r * gh_[j][0]);
        scale.y() += std::abs(r * gh_[j][1]);
        m.add_row(gh_[j][0], gh_[j][1], -bh_[j]);
      }
    }
    bool kkt = true;
    for (int k = 0; k < 2; ++k) {
      const double tol = 1e-12 * (1.0 + scale[k]);
      const bool ok = lo[k] == hi[k] || std::abs(grad[k]) <= tol || (u[k] == lo[k] && grad[k] > 0.0) ||
                      (u[k] == hi[k] && grad[k] < 0.0);
      kkt = kkt && ok;
    }
    if (kkt) break;
    const Vec2 um = m.box_min(lo, hi);
    const Vec2 d = um - u;
    if (d.x() == 0.0 && d.y() == 0.0) break;  // u minimises its own model: KKT up to round-off
    const double f0 = phi(u, un, n), gd = grad.dot(d);
    double step = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 50; ++ls) {
      const Vec2 uc = step == 1.0 ? um : Vec2((u + step * d).cwiseMax(lo).cwiseMin(hi));
      if (phi(uc, un, n) <= f0 + 1e-4 * step * std::min(gd, 0.0)) {
        accepted = true;
        u = uc;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) return delegate(p, out);
  }
  out.status = QpStatus::kOptimal;
  out.u = u;
  out.iterations = it;
  for (int j = 0; j < n; ++j) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    out.gamma[j] = std::max(r.gamma_ref, -(r.c + r.g.dot(u)) / r.alpha);
  }
  for (int j = n; j < kMaxQpRows; ++j) out.gamma[j] = 0.0;
  cbf_qp_finalize(p, out);
  return out.status;
}

}  // namespace flockbox
