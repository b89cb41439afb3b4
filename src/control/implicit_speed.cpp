#include "control/implicit_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <numeric>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

namespace flockbox {

FixedPointResult iterate_fixed_point(std::span<double> v, int max_iters, double tol,
                                     const SpeedSweep& sweep) {
  FixedPointResult r;
  const std::size_t n = v.size();
  std::vector<double> prev(v.begin(), v.end());
  std::vector<double> next(n, 0.0);
  double first = -1.0;
  double last = -1.0;
  for (int k = 0; k < max_iters; ++k) {
    sweep(prev, next);
    double res = 0.0;
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(next[i])) { ok = false; break; }
      res = std::max(res, std::abs(next[i] - prev[i]));
    }
    if (!ok || !std::isfinite(res)) {
      r.diverged = true;
      break;  // keep prev: the last finite iterate
    }
    r.iterations = k + 1;
    if (last > 0.0) r.rate = res / last;
    if (first < 0.0) first = res;
    r.residual = res;
    prev.swap(next);
    if (res <= tol) {
      r.converged = true;
      break;
    }
    if (res > 1e6 * std::max(first, std::numeric_limits<double>::min())) {
      r.diverged = true;
      break;
    }
    last = res;
  }
  std::copy(prev.begin(), prev.end(), v.begin());
  return r;
}

AffineSpeedSystem probe_affine_sweep(int n, const SpeedSweep& sweep, double singular_tol) {
  if (n < 0) throw std::invalid_argument("probe_affine_sweep: n = " + std::to_string(n) + " < 0");
  AffineSpeedSystem s;
  const auto un = static_cast<std::size_t>(n);
  s.M = Eigen::MatrixXd::Zero(n, n);
  s.b = Eigen::VectorXd::Zero(n);
  if (n == 0) {
    s.sigma_min = 1.0;
    s.jacobi_contracts = true;
    return s;
  }
  std::vector<double> in(un, 0.0), out(un, 0.0);
  sweep(in, out);
  s.b = Eigen::Map<const Eigen::VectorXd>(out.data(), n);
  for (int k = 0; k < n; ++k) {
    in.assign(un, 0.0);
    in[static_cast<std::size_t>(k)] = 1.0;
    sweep(in, out);
    s.M.col(k) = Eigen::Map<const Eigen::VectorXd>(out.data(), n) - s.b;
  }
  s.finite = s.M.allFinite() && s.b.allFinite();
  if (!s.finite) {
    s.singular = true;
    return s;
  }
  s.spectral_radius = s.M.eigenvalues().cwiseAbs().maxCoeff();
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - s.M;
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  s.sigma_min = sv(n - 1);
  s.singular = s.sigma_min <= singular_tol * std::max(1.0, sv(0));
  s.jacobi_contracts = s.spectral_radius < 1.0;
  return s;
}

bool solve_affine_direct(const AffineSpeedSystem& sys, std::span<double> v) {
  const auto n = sys.b.size();
  if (!sys.finite || sys.singular || static_cast<Eigen::Index>(v.size()) != n) return false;
  const Eigen::VectorXd x =
      (Eigen::MatrixXd::Identity(n, n) - sys.M).partialPivLu().solve(sys.b);
  if (!x.allFinite()) return false;
  std::copy(x.data(), x.data() + n, v.begin());
  return true;
}

namespace {

void check_rows(const AffineSpeedRows& rows, std::size_t v_size) {
  const std::size_t n = rows.b.size();
  if (rows.offsets.size() != n + 1 || rows.offsets.front() != 0 ||
      static_cast<std::size_t>(rows.offsets.back()) != rows.cols.size() || rows.cols.size() != rows.coef.size() ||
      v_size != n)
    throw std::invalid_argument("affine speed rows: n = " + std::to_string(n) + ", offsets " +
                                std::to_string(rows.offsets.size()) + ", cols " + std::to_string(rows.cols.size()) +
                                ", coef " + std::to_string(rows.coef.size()) + ", v " + std::to_string(v_size) +
                                " do not fit");
  for (int c : rows.cols)
    if (c < 0 || static_cast<std::size_t>(c) >= n)
      throw std::invalid_argument("affine speed rows: column " + std::to_string(c) + " outside [0, " +
                                  std::to_string(n) + ")");
}

constexpr Eigen::Index kDenseComponentMax = 128;  // unknowns; measured crossover on the bench scenes

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

void sweep_affine_rows(const AffineSpeedRows& rows, std::span<const double> prev, std::span<double> next) {
  const int n = rows.size();
  for (int i = 0; i < n; ++i) {
    double v = rows.b[static_cast<std::size_t>(i)];
    for (int k = rows.offsets[static_cast<std::size_t>(i)]; k < rows.offsets[static_cast<std::size_t>(i) + 1]; ++k)
      v += rows.coef[static_cast<std::size_t>(k)] * prev[static_cast<std::size_t>(rows.cols[static_cast<std::size_t>(k)])];
    next[static_cast<std::size_t>(i)] = v;
  }
}

double affine_rows_residuals(const AffineSpeedRows& rows, std::span<const double> v, std::span<double> out) {
  check_rows(rows, v.size());
  if (out.size() != v.size())
    throw std::invalid_argument("affine_rows_residuals: out has " + std::to_string(out.size()) + " entries, need " +
                                std::to_string(v.size()));
  sweep_affine_rows(rows, v, out);
  double m = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    out[i] = std::abs(out[i] - v[i]);
    m = std::max(m, out[i]);
  }
  return m;
}

DirectSolveResult solve_affine_rows_direct(const AffineSpeedRows& rows, std::span<const int> anchors,
                                           const DirectSolveOptions& options, std::span<double> v) {
  check_rows(rows, v.size());
  const int n = rows.size();
  DirectSolveResult res;
  // Components of the row graph (union-find), each listed in increasing agent order.
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (int i = 0; i < n; ++i)
    for (int k = rows.offsets[static_cast<std::size_t>(i)]; k < rows.offsets[static_cast<std::size_t>(i) + 1]; ++k) {
      const int a = find_root(parent, i), b = find_root(parent, rows.cols[static_cast<std::size_t>(k)]);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<std::vector<int>> comps;
  std::vector<int> comp_of(static_cast<std::size_t>(n), -1), local(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const int r = find_root(parent, i);
    if (comp_of[static_cast<std::size_t>(r)] < 0) {
      comp_of[static_cast<std::size_t>(r)] = static_cast<int>(comps.size());
      comps.emplace_back();
    }
    auto& c = comps[static_cast<std::size_t>(comp_of[static_cast<std::size_t>(r)])];
    local[static_cast<std::size_t>(i)] = static_cast<int>(c.size());
    c.push_back(i);
  }
  res.components = static_cast<int>(comps.size());

  std::vector<char> is_anchor(static_cast<std::size_t>(n), 0);
  for (int a : anchors)
    if (a >= 0 && a < n) is_anchor[static_cast<std::size_t>(a)] = 1;
  std::vector<char> singular_agent(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& c : comps) {
    const auto m = static_cast<Eigen::Index>(c.size());
    bool anchored = false;
    trip.clear();
    Eigen::VectorXd b(m);
    for (Eigen::Index li = 0; li < m; ++li) {
      const int i = c[static_cast<std::size_t>(li)];
      anchored = anchored || is_anchor[static_cast<std::size_t>(i)];
      b(li) = rows.b[static_cast<std::size_t>(i)];
      trip.emplace_back(li, li, 1.0);
      for (int k = rows.offsets[static_cast<std::size_t>(i)]; k < rows.offsets[static_cast<std::size_t>(i) + 1]; ++k)
        trip.emplace_back(li, local[static_cast<std::size_t>(rows.cols[static_cast<std::size_t>(k)])],
                          -rows.coef[static_cast<std::size_t>(k)]);
    }
    if (!anchored) ++res.leaderless_components;
    Eigen::SparseMatrix<double> A(m, m);
    A.setFromTriplets(trip.begin(), trip.end());  // duplicates are summed
    Eigen::VectorXd x;
    bool ok = true;
    // Small components: dense partial-pivoting LU (SparseLU's ordering and supernodes cost more than
    // the whole factorisation below a few hundred unknowns); large ones: SparseLU with COLAMD.
    auto solve_with = [&](auto& lu) {
      x = lu.solve(b);
      ok = x.allFinite();
      if (ok) {
        const Eigen::VectorXd r = b - A * x;
        if (r.cwiseAbs().maxCoeff() > options.tol) x += lu.solve(r);  // one step of iterative refinement
      }
    };
    if (m <= kDenseComponentMax) {
      const Eigen::MatrixXd dense(A);
      Eigen::PartialPivLU<Eigen::MatrixXd> lu(dense);
      solve_with(lu);
    } else {
      Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
      lu.compute(A);
      ok = lu.info() == Eigen::Success;
      if (ok) solve_with(lu);
    }
    // ‖x‖ ≤ ‖A⁻¹‖‖b‖: a solution far larger than b means I − C is (numerically) singular.
    ok = ok && x.allFinite() &&
         x.cwiseAbs().maxCoeff() * options.singular_tol <= std::max(b.cwiseAbs().maxCoeff(), 1e-300);
    if (!ok) {
      ++res.singular_components;
      for (int i : c) singular_agent[static_cast<std::size_t>(i)] = 1;
      continue;
    }
    for (Eigen::Index li = 0; li < m; ++li) v[static_cast<std::size_t>(c[static_cast<std::size_t>(li)])] = x(li);
  }
  if (res.singular_components > 0) {
    // Jacobi on the singular components only (their rows reference their own members).
    std::vector<double> prev(v.begin(), v.end()), next(prev.size());
    for (int it = 0; it < options.fallback_max_iters; ++it) {
      sweep_affine_rows(rows, prev, next);
      bool finite = true;
      for (int i = 0; i < n; ++i) finite = finite && std::isfinite(next[static_cast<std::size_t>(i)]);
      if (!finite) break;
      for (int i = 0; i < n; ++i)
        if (singular_agent[static_cast<std::size_t>(i)]) prev[static_cast<std::size_t>(i)] = next[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < n; ++i)
      if (singular_agent[static_cast<std::size_t>(i)]) v[static_cast<std::size_t>(i)] = prev[static_cast<std::size_t>(i)];
  }
  std::vector<double> r(static_cast<std::size_t>(n));
  res.residual = affine_rows_residuals(rows, std::span<const double>(v.data(), v.size()), r);
  res.converged = res.residual <= options.tol;
  return res;
}

namespace {

NominalCommand call_with_speeds(int i, const OwnMeasurement& self,
                                const std::vector<NeighborMessage>& nbrs,
                                std::vector<NeighborMessage>& scratch, std::span<const double> v,
                                const std::function<NominalCommand(int, const LocalView&)>& law) {
  scratch.assign(nbrs.begin(), nbrs.end());
  for (NeighborMessage& nb : scratch) {
    if (nb.id < 0 || static_cast<std::size_t>(nb.id) >= v.size()) {
      throw std::invalid_argument("implicit speed: neighbour id " + std::to_string(nb.id) +
                                  " outside [0, " + std::to_string(v.size()) + ")");
    }
    nb.v = v[static_cast<std::size_t>(nb.id)];
  }
  return law(i, LocalView{self, scratch});
}

}  // namespace

SpeedSweep make_speed_sweep(std::span<const OwnMeasurement> selves,
                            std::span<const std::vector<NeighborMessage>> neighbors,
                            std::function<NominalCommand(int, const LocalView&)> law) {
  if (selves.size() != neighbors.size()) {
    throw std::invalid_argument("make_speed_sweep: " + std::to_string(selves.size()) +
                                " agents but " + std::to_string(neighbors.size()) +
                                " neighbour lists");
  }
  auto scratch = std::make_shared<std::vector<NeighborMessage>>();
  return [selves, neighbors, law = std::move(law), scratch](std::span<const double> v_prev,
                                                            std::span<double> v_next) {
    for (std::size_t i = 0; i < selves.size(); ++i) {
      v_next[i] = call_with_speeds(static_cast<int>(i), selves[i], neighbors[i], *scratch, v_prev, law).v;
    }
  };
}

std::vector<NominalCommand> evaluate_commands(
    std::span<const OwnMeasurement> selves, std::span<const std::vector<NeighborMessage>> neighbors,
    const std::function<NominalCommand(int, const LocalView&)>& law, std::span<const double> v) {
  std::vector<NominalCommand> out;
  out.reserve(selves.size());
  std::vector<NeighborMessage> scratch;
  for (std::size_t i = 0; i < selves.size(); ++i) {
    out.push_back(call_with_speeds(static_cast<int>(i), selves[i], neighbors[i], scratch, v, law));
  }
  return out;
}

}  // namespace flockbox
