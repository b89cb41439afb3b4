#include "control/implicit_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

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
