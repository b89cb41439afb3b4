#pragma once
// Seeded random CBF-QP instances for the solver tests and the benchmark.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "safety/cbf_qp_problem.hpp"

namespace flockbox::testing {

struct QpInstance {
  Vec2 u_nom = Vec2::Zero(), lo = Vec2(-2.0, -3.0), hi = Vec2(2.0, 3.0);
  std::vector<CbfRow> rows;
  CbfQpProblem problem() const { return CbfQpProblem{u_nom, lo, hi, rows}; }
};

enum class QpFamily : int {
  kGeneric, kParallel, kDuplicate, kFarNominal, kTinyG, kZeroG, kMany20, kMany64, kTinyAlpha,
  kGammaRefZero, kNonPositiveAlpha, kGammaCap, kFlatBox, kCount
};

inline const char* family_name(QpFamily f) {
  static const char* names[] = {"generic", "parallel", "duplicate", "far_nominal", "tiny_g", "zero_g", "many20",
                                "many64", "tiny_alpha", "gamma_ref0", "alpha_le0", "gamma_cap", "flat_box"};
  return names[static_cast<int>(f)];
}

/// Row as in a real run: c, g of mixed sign, α log-uniform in [0.01, 10], γ_ref = 1.
inline CbfRow realistic_row(Rng& rng) {
  CbfRow r;
  r.c = 2.0 * rng.normal();
  r.g = Vec2(rng.normal(), rng.normal());
  r.alpha = std::pow(10.0, rng.uniform(-2.0, 1.0));
  r.gamma_ref = 1.0;
  return r;
}

inline QpInstance realistic_instance(Rng& rng, int n) {
  QpInstance q;
  q.u_nom = Vec2(2.0 * rng.normal(), 3.0 * rng.normal());
  for (int j = 0; j < n; ++j) q.rows.push_back(realistic_row(rng));
  return q;
}

inline QpInstance random_instance(Rng& rng, QpFamily f) {
  const int n = f == QpFamily::kMany20 ? 20 : f == QpFamily::kMany64 ? 64 : f == QpFamily::kDuplicate ? 1 + static_cast<int>(rng.index(5)) : 1 + static_cast<int>(rng.index(10));
  QpInstance q = realistic_instance(rng, n);
  for (CbfRow& r : q.rows) r.gamma_ref = rng.uniform() < 0.5 ? 1.0 : rng.uniform(0.0, 2.0);
  switch (f) {
    case QpFamily::kParallel: {
      const Vec2 g0(rng.normal(), rng.normal());
      for (CbfRow& r : q.rows) r.g = g0 * (rng.uniform() < 0.5 ? -1.0 : 1.0) * std::pow(10.0, rng.uniform(-1, 1));
      break;
    }
    case QpFamily::kDuplicate: {
      const std::size_t k = q.rows.size();
      for (std::size_t j = 0; j < k; ++j) q.rows.push_back(q.rows[j]);
      break;
    }
    case QpFamily::kFarNominal: q.u_nom *= 30.0; break;
    case QpFamily::kTinyG:
      for (CbfRow& r : q.rows)
        if (rng.uniform() < 0.5) r.g *= 1e-12;
      break;
    case QpFamily::kZeroG:
      for (CbfRow& r : q.rows)
        if (rng.uniform() < 0.5) r.g.setZero();
      break;
    case QpFamily::kTinyAlpha:
      for (CbfRow& r : q.rows) r.alpha = std::pow(10.0, rng.uniform(-6.0, -2.0));
      break;
    case QpFamily::kGammaRefZero:
      for (CbfRow& r : q.rows) r.gamma_ref = 0.0;
      break;
    case QpFamily::kNonPositiveAlpha:
      for (CbfRow& r : q.rows)
        if (rng.uniform() < 0.3) r.alpha = rng.uniform() < 0.3 ? 0.0 : -rng.uniform(0.0, 1.0);
      break;
    case QpFamily::kGammaCap:
      for (CbfRow& r : q.rows)
        if (rng.uniform() < 0.5) r.gamma_max = rng.uniform(0.5, 5.0);
      break;
    case QpFamily::kFlatBox:
      if (rng.uniform() < 0.5) q.hi.x() = q.lo.x() = rng.uniform(-2.0, 2.0);
      else q.hi.y() = q.lo.y() = rng.uniform(-3.0, 3.0);
      break;
    default: break;
  }
  if (q.rows.size() > static_cast<std::size_t>(kMaxQpRows)) q.rows.resize(kMaxQpRows);
  return q;
}

}  // namespace flockbox::testing
