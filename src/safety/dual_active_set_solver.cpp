#include "safety/dual_active_set_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flockbox {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

DualActiveSetSolver::DualActiveSetSolver(int max_vars, int max_eq, int max_ineq)
    : nmax_(std::max(max_vars, 1)), memax_(std::max(max_eq, 0)), mimax_(std::max(max_ineq, 0)) {
  J_.setZero(nmax_, nmax_);
  R_.setZero(nmax_, nmax_);
  d_.setZero(nmax_);
  zstep_.setZero(nmax_);
  r_.setZero(nmax_);
  mult_.setZero(nmax_);
  nrm_.setZero(std::max(mimax_, 1));
  col_.setZero(nmax_);
  active_.setZero(nmax_);
  is_active_.setConstant(std::max(mimax_, 1), false);
  cbf_C_.setZero(nmax_, std::max(mimax_, 1));
  cbf_a_.setZero(nmax_);
  cbf_b_.setZero(std::max(mimax_, 1));
  cbf_z_.setZero(nmax_);
}

QpStatus DualActiveSetSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& a,
                                    const Eigen::Ref<const Eigen::MatrixXd>& CE, const Eigen::Ref<const Eigen::VectorXd>& be,
                                    const Eigen::Ref<const Eigen::MatrixXd>& CI, const Eigen::Ref<const Eigen::VectorXd>& bi,
                                    Eigen::Ref<Eigen::VectorXd> z) {
  return run(G, false, a, CE, be, CI, bi, z);
}

void DualActiveSetSolver::compute_direction(int n, const double* np) {
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += J_(k, i) * np[k];
    d_(i) = s;
  }
  for (int k = 0; k < n; ++k) {
    double s = 0.0;
    for (int j = q_; j < n; ++j) s += J_(k, j) * d_(j);
    zstep_(k) = s;
  }
  for (int i = q_ - 1; i >= 0; --i) {
    double s = d_(i);
    for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * r_(k);
    r_(i) = s / R_(i, i);
  }
}

void DualActiveSetSolver::add_active(int n, int index) {
  for (int j = n - 1; j > q_; --j) {
    const double a = d_(j - 1), b = d_(j);
    if (b == 0.0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    d_(j - 1) = h;
    d_(j) = 0.0;
    for (int k = 0; k < n; ++k) {
      const double x = J_(k, j - 1), y = J_(k, j);
      J_(k, j - 1) = c * x + s * y;
      J_(k, j) = -s * x + c * y;
    }
  }
  for (int i = 0; i <= q_; ++i) R_(i, q_) = d_(i);
  active_(q_) = index;
  ++q_;
}

void DualActiveSetSolver::drop_active(int n, int pos) {
  for (int j = pos; j < q_ - 1; ++j) {
    for (int i = 0; i < q_; ++i) R_(i, j) = R_(i, j + 1);
    active_(j) = active_(j + 1);
    mult_(j) = mult_(j + 1);
  }
  for (int j = pos; j < q_ - 1; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    for (int k = j; k < q_ - 1; ++k) {
      const double x = R_(j, k), y = R_(j + 1, k);
      R_(j, k) = c * x + s * y;
      R_(j + 1, k) = -s * x + c * y;
    }
    for (int k = 0; k < n; ++k) {
      const double x = J_(k, j), y = J_(k, j + 1);
      J_(k, j) = c * x + s * y;
      J_(k, j + 1) = -s * x + c * y;
    }
  }
  --q_;
  for (int i = 0; i < nmax_; ++i) R_(i, q_) = 0.0;
}

void DualActiveSetSolver::invert_factor(int n) {
  for (int c = 0; c < n; ++c) {
    for (int i = n - 1; i >= 0; --i) {
      double s = (i == c) ? 1.0 : 0.0;
      for (int k = i + 1; k < n; ++k) s -= R_(k, i) * J_(k, c);
      J_(i, c) = s / R_(i, i);
    }
  }
}

bool DualActiveSetSolver::start_unconstrained(const Mat& G, bool identity, const Vec& a, Eigen::Ref<Eigen::VectorXd> z,
                                              int n) {
  R_.topLeftCorner(n, n).setZero();
  if (identity) {
    J_.topLeftCorner(n, n).setIdentity();
    for (int i = 0; i < n; ++i) z(i) = -a(i);
    return true;
  }
  // Cholesky G = L Lᵀ (L in the lower part of R_), then J = L⁻ᵀ.
  for (int j = 0; j < n; ++j) {
    double s = G(j, j);
    for (int k = 0; k < j; ++k) s -= R_(j, k) * R_(j, k);
    if (!(s > 0.0)) return false;
    R_(j, j) = std::sqrt(s);
    for (int i = j + 1; i < n; ++i) {
      double t = G(i, j);
      for (int k = 0; k < j; ++k) t -= R_(i, k) * R_(j, k);
      R_(i, j) = t / R_(j, j);
    }
  }
  invert_factor(n);
  R_.topLeftCorner(n, n).setZero();
  for (int i = 0; i < n; ++i) {  // col_ = Jᵀa, z = −J col_
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += J_(k, i) * a(k);
    col_(i) = s;
  }
  for (int k = 0; k < n; ++k) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += J_(k, i) * col_(i);
    z(k) = -s;
  }
  return true;
}

double DualActiveSetSolver::objective_at(const Mat& G, bool identity, const Vec& a,
                                         const Eigen::Ref<Eigen::VectorXd>& z, int n) const {
  double f = 0.0;
  for (int i = 0; i < n; ++i) {
    double gz = 0.0;
    if (identity) {
      gz = z(i);
    } else {
      for (int k = 0; k < n; ++k) gz += G(i, k) * z(k);
    }
    f += z(i) * (0.5 * gz + a(i));
  }
  return f;
}

// Equalities: full steps, never dropped. False: dependent equalities.
bool DualActiveSetSolver::add_equalities(const Mat& CE, const Vec& be, Eigen::Ref<Eigen::VectorXd> z, int n) {
  for (int i = 0; i < static_cast<int>(CE.cols()); ++i) {
    const double* np = CE.col(i).data();
    compute_direction(n, np);
    double zn = 0.0, dd = 0.0;
    for (int j = 0; j < n; ++j) dd += d_(j) * d_(j);
    for (int j = q_; j < n; ++j) zn += d_(j) * d_(j);
    if (!(zn > 1e-20 * dd)) return false;
    const double s = CE.col(i).dot(z) - be(i);
    const double t = -s / zn;
    for (int k = 0; k < n; ++k) z(k) += t * zstep_(k);
    for (int k = 0; k < q_; ++k) mult_(k) -= t * r_(k);
    mult_(q_) = t;
    add_active(n, i);
  }
  return true;
}

int DualActiveSetSolver::most_violated(const Mat& CI, const Vec& bi, const Eigen::Ref<Eigen::VectorXd>& z, int n) const {
  int p = -1;
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(CI.cols()); ++i) {
    if (is_active_(i) || nrm_(i) == 0.0) {
      if (nrm_(i) == 0.0 && bi(i) > 1e-12 * (1.0 + std::abs(bi(i)))) return -2;
      continue;
    }
    double s = -bi(i), mag = std::abs(bi(i));
    for (int k = 0; k < n; ++k) {
      const double t = CI(k, i) * z(k);
      s += t;
      mag += std::abs(t);
    }
    if (s < -1e-12 * (1.0 + mag)) {
      const double v = s / nrm_(i);
      if (v < worst) {
        worst = v;
        p = i;
      }
    }
  }
  return p;
}

QpStatus DualActiveSetSolver::add_inequality(int p, const Mat& CI, const Vec& bi, Eigen::Ref<Eigen::VectorXd> z, int n,
                                             int me) {
  const double* np = CI.col(p).data();
  double up = 0.0;
  for (;;) {
    if (++iterations_ > max_iterations) return QpStatus::kMaxIterations;
    compute_direction(n, np);
    int l = -1;
    double t1 = kInf;
    for (int k = 0; k < q_; ++k) {
      if (active_(k) >= me && r_(k) > 0.0) {
        const double ratio = mult_(k) / r_(k);
        if (ratio < t1) {
          t1 = ratio;
          l = k;
        }
      }
    }
    double zn = 0.0, dd = 0.0;
    for (int j = 0; j < n; ++j) dd += d_(j) * d_(j);
    for (int j = q_; j < n; ++j) zn += d_(j) * d_(j);
    const bool full = zn > 1e-20 * dd;
    if (!full && l < 0) return QpStatus::kInfeasible;
    const double s = CI.col(p).dot(z) - bi(p);
    const double t2 = full ? std::max(-s / zn, 0.0) : kInf;
    const double t = std::min(t1, t2);
    if (full)
      for (int k = 0; k < n; ++k) z(k) += t * zstep_(k);
    for (int k = 0; k < q_; ++k) mult_(k) -= t * r_(k);
    up += t;
    if (full && t2 <= t1) {
      mult_(q_) = up;
      add_active(n, me + p);
      is_active_(p) = true;
      return QpStatus::kOptimal;
    }
    is_active_(active_(l) - me) = false;
    drop_active(n, l);
  }
}

QpStatus DualActiveSetSolver::run(const Eigen::Ref<const Eigen::MatrixXd>& G, bool identity,
                                  const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& CE,
                                  const Eigen::Ref<const Eigen::VectorXd>& be, const Eigen::Ref<const Eigen::MatrixXd>& CI,
                                  const Eigen::Ref<const Eigen::VectorXd>& bi, Eigen::Ref<Eigen::VectorXd> z) {
  const int n = static_cast<int>(a.size());
  const int me = static_cast<int>(CE.cols()), mi = static_cast<int>(CI.cols());
  iterations_ = 0;
  q_ = 0;
  objective_ = 0.0;
  if (n < 1 || n > nmax_ || me > memax_ || mi > mimax_ || z.size() != n || be.size() != me || bi.size() != mi ||
      (me > 0 && CE.rows() != n) || (mi > 0 && CI.rows() != n) || (!identity && (G.rows() != n || G.cols() != n)))
    return QpStatus::kInvalidInput;
  if (!a.allFinite() || !be.allFinite() || !bi.allFinite() || (me > 0 && !CE.allFinite()) ||
      (mi > 0 && !CI.allFinite()) || (!identity && !G.allFinite()))
    return QpStatus::kInvalidInput;
  if (!start_unconstrained(G, identity, a, z, n)) return QpStatus::kInvalidInput;
  for (int i = 0; i < mi; ++i) {
    nrm_(i) = CI.col(i).norm();
    is_active_(i) = false;
  }
  auto finish = [&](QpStatus st) {
    objective_ = objective_at(G, identity, a, z, n);
    return st;
  };
  if (!add_equalities(CE, be, z, n)) return finish(QpStatus::kInfeasible);
  for (;;) {
    const int p = most_violated(CI, bi, z, n);
    if (p == -2) return finish(QpStatus::kInfeasible);
    if (p < 0) return finish(QpStatus::kOptimal);
    if (const QpStatus st = add_inequality(p, CI, bi, z, n, me); st != QpStatus::kOptimal) return finish(st);
  }
}

QpStatus DualActiveSetSolver::solve_cbf(const CbfQpProblem& p, CbfQpSolution& out) {
  if (!cbf_qp_input_valid(p)) {
    out = cbf_qp_invalid_solution(p);
    return out.status;
  }
  const int N = static_cast<int>(p.rows.size());
  const int n = 2 + N;
  int ncap = 0;
  for (const CbfRow& r : p.rows) ncap += r.gamma_max > 0.0 ? 1 : 0;
  const int m = N + 4 + N + ncap;
  if (n > nmax_ || m > mimax_) {
    out = cbf_qp_invalid_solution(p);
    return out.status;
  }
  cbf_C_.topLeftCorner(n, m).setZero();
  int col = 0;
  for (int j = 0; j < N; ++j, ++col) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    cbf_C_(0, col) = r.g.x();
    cbf_C_(1, col) = r.g.y();
    cbf_C_(2 + j, col) = r.alpha;
    cbf_b_(col) = -r.c;
  }
  const int box0 = col;
  for (int k = 0; k < 2; ++k) {
    cbf_C_(k, col) = 1.0;
    cbf_b_(col++) = p.lo[k];
    cbf_C_(k, col) = -1.0;
    cbf_b_(col++) = -p.hi[k];
  }
  const int gam0 = col;
  for (int j = 0; j < N; ++j, ++col) {
    cbf_C_(2 + j, col) = 1.0;
    cbf_b_(col) = 0.0;
  }
  for (int j = 0; j < N; ++j) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    if (r.gamma_max > 0.0) {
      cbf_C_(2 + j, col) = -1.0;
      cbf_b_(col++) = -r.gamma_max;
    }
  }
  cbf_a_(0) = -p.u_nom.x();
  cbf_a_(1) = -p.u_nom.y();
  for (int j = 0; j < N; ++j) cbf_a_(2 + j) = -p.rows[static_cast<std::size_t>(j)].gamma_ref;

  const QpStatus st = run(J_.topLeftCorner(n, n), true, cbf_a_.head(n), cbf_C_.topLeftCorner(n, 0), cbf_b_.head(0),
                          cbf_C_.topLeftCorner(n, m), cbf_b_.head(m), cbf_z_.head(n));
  out = CbfQpSolution{};
  out.status = st;
  out.iterations = iterations_;
  if (st == QpStatus::kOptimal) {
    out.u = Vec2(cbf_z_(0), cbf_z_(1));
    for (int j = 0; j < N; ++j) out.gamma[j] = cbf_z_(2 + j);
    for (int k = 0; k < q_; ++k) {  // snap active simple bounds exactly
      const int c = active_(k);
      if (c >= box0 && c < gam0) {
        const int kk = (c - box0) / 2;
        out.u[kk] = ((c - box0) % 2 == 0) ? p.lo[kk] : p.hi[kk];
      } else if (c >= gam0 && c < gam0 + N) {
        out.gamma[c - gam0] = 0.0;
      }
    }
    int cc = gam0 + N;
    for (int j = 0; j < N; ++j) {
      const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
      if (r.gamma_max > 0.0) {
        for (int k = 0; k < q_; ++k)
          if (active_(k) == cc) out.gamma[j] = r.gamma_max;
        ++cc;
      }
    }
  } else {
    // Infeasible / iteration cap: the minimiser of the box and γ bounds alone.
    out.u = p.u_nom.cwiseMax(p.lo).cwiseMin(p.hi);
    for (int j = 0; j < N; ++j) {
      const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
      double g = std::max(r.gamma_ref, 0.0);
      if (r.gamma_max > 0.0) g = std::min(g, r.gamma_max);
      out.gamma[j] = g;
    }
  }
  cbf_qp_finalize(p, out);
  return st;
}

}  // namespace flockbox
