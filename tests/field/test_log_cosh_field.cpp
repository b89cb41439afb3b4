#include "field/log_cosh_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "field/quadratic_field.hpp"

namespace flockbox {
namespace {

constexpr int kPoints = 1000;

LogCoshField make_field() {
  const QuadraticField q = QuadraticField::from_axes(0.3, 1.2, -0.4, Vec2(-1.0, 2.0));
  const std::vector<LogCoshTerm> terms{{Vec2(1.0, 0.5), 0.8}, {Vec2(-0.3, 2.0), 1.5}, {Vec2(0.7, -0.7), 0.3}};
  return LogCoshField(q.H(), q.source(), 0.9, terms);
}

TEST(LogCosh, SafeLogCoshMatchesNaiveAndDoesNotOverflow) {
  for (double x : {-20.0, -3.0, -0.5, 0.0, 1e-3, 0.5, 3.0, 20.0})
    EXPECT_NEAR(log_cosh(x), std::log(std::cosh(x)), 1e-13 * (1.0 + std::abs(x))) << x;
  EXPECT_DOUBLE_EQ(log_cosh(0.0), 0.0);
  EXPECT_NEAR(log_cosh(1000.0), 1000.0 - std::log(2.0), 1e-9);  // naive cosh overflows here
  EXPECT_TRUE(std::isfinite(log_cosh(-1e300)));
}

TEST(LogCoshField, DerivativesMatchCentralDifferences) {
  const LogCoshField f = make_field();
  Rng rng(2024);
  const double h = 1e-5;
  for (int k = 0; k < kPoints; ++k) {
    const Vec2 p(rng.uniform(-8, 8), rng.uniform(-8, 8));
    Vec2 fd_grad;
    Mat2 fd_hess;
    for (int a = 0; a < 2; ++a) {
      Vec2 e = Vec2::Zero();
      e[a] = h;
      fd_grad[a] = (f.value(p + e) - f.value(p - e)) / (2 * h);
      fd_hess.col(a) = (f.gradient(p + e) - f.gradient(p - e)) / (2 * h);
    }
    const Vec2 g = f.gradient(p);
    ASSERT_LT((g - fd_grad).norm(), 1e-6 * (1.0 + g.norm())) << "at p = " << p.transpose();
    ASSERT_LT((f.hessian(p) - fd_hess).norm(), 1e-6) << "at p = " << p.transpose();
    ASSERT_LT((f.hessian(p) - f.hessian(p).transpose()).norm(), 1e-15);
  }
}

TEST(LogCoshField, SourceIsTheMaximum) {
  const LogCoshField f = make_field();
  EXPECT_LT(f.gradient(f.source()).norm(), 1e-15);
  Rng rng(3);
  for (int k = 0; k < kPoints; ++k) {
    const Vec2 p = f.source() + Vec2(rng.uniform(-5, 5), rng.uniform(-5, 5));
    ASSERT_LT(f.value(p), f.value(f.source()));
  }
}

TEST(LogCoshField, CurvatureBoundsHoldAndAreNotQuadratic) {
  const LogCoshField f = make_field();
  const QuadraticField q(f.H(), f.source());
  Rng rng(99);
  double lo_seen = 1e300, hi_seen = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const Vec2 p(rng.uniform(-30, 30), rng.uniform(-30, 30));
    Eigen::SelfAdjointEigenSolver<Mat2> es(-f.hessian(p));
    ASSERT_GE(es.eigenvalues()[0], f.curvature_lower() - 1e-12) << p.transpose();
    ASSERT_LE(es.eigenvalues()[1], f.curvature_upper() + 1e-12) << p.transpose();
    lo_seen = std::min(lo_seen, es.eigenvalues()[0]);
    hi_seen = std::max(hi_seen, es.eigenvalues()[1]);
  }
  EXPECT_NEAR(f.curvature_lower(), q.curvature_lower(), 1e-14);
  EXPECT_GT(f.curvature_upper(), q.curvature_upper() + 0.5);
  // The Hessian varies over space (unlike the quadratic).
  EXPECT_GT(hi_seen - lo_seen, q.curvature_upper() - q.curvature_lower() + 0.1);
}

TEST(LogCoshField, UpperBoundTightForAlignedTerm) {
  // One term along H's major axis: at c, −∇²J = 2H + (β/s) w wᵀ, whose top eigenvalue is the bound.
  const QuadraticField q = QuadraticField::from_axes(0.5, 2.0, 0.3, Vec2(0.0, 0.0));
  const Vec2 major(-std::sin(0.3), std::cos(0.3));
  const std::vector<LogCoshTerm> terms{{1.7 * major, 0.6}};
  const LogCoshField f(q.H(), q.source(), 1.3, terms);
  Eigen::SelfAdjointEigenSolver<Mat2> es(-f.hessian(f.source()));
  EXPECT_NEAR(es.eigenvalues()[1], f.curvature_upper(), 1e-12);
  EXPECT_NEAR(f.curvature_upper(), 4.0 + 1.3 * 1.7 * 1.7 / 0.6, 1e-12);
  // Far along the ridge direction the extra curvature vanishes: sech² → 0.
  Eigen::SelfAdjointEigenSolver<Mat2> far(-f.hessian(1e3 * major));
  EXPECT_NEAR(far.eigenvalues()[1], 4.0, 1e-9);
}

TEST(LogCoshField, BetaZeroEqualsQuadratic) {
  const LogCoshField f0 = [] {
    const std::vector<LogCoshTerm> terms{{Vec2(1.0, 2.0), 0.5}};
    return LogCoshField(Mat2::Identity() * 2.0, Vec2(1.0, 1.0), 0.0, terms);
  }();
  const QuadraticField q(Mat2::Identity() * 2.0, Vec2(1.0, 1.0));
  const Vec2 p(3.0, -4.0);
  EXPECT_DOUBLE_EQ(f0.value(p), q.value(p));
  EXPECT_EQ(f0.gradient(p), q.gradient(p));
  EXPECT_EQ(f0.hessian(p), q.hessian(p));
}

TEST(LogCoshField, RejectsBadParameters) {
  const std::vector<LogCoshTerm> good{{Vec2(1.0, 0.0), 1.0}};
  const std::vector<LogCoshTerm> bad_s{{Vec2(1.0, 0.0), 1.0}, {Vec2(0.0, 1.0), -0.25}};
  Mat2 indefinite;
  indefinite << 1.0, 0.0, 0.0, -3.0;
  try {
    LogCoshField f(Mat2::Identity(), Vec2::Zero(), 1.0, bad_s);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("term 1"), std::string::npos) << m;
    EXPECT_NE(m.find("-0.25"), std::string::npos) << m;
  }
  try {
    LogCoshField f(Mat2::Identity(), Vec2::Zero(), -0.5, good);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-0.5"), std::string::npos) << e.what();
  }
  try {
    LogCoshField f(indefinite, Vec2::Zero(), 1.0, good);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eigenvalues -3 and 1"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(LogCoshField(Mat2::Identity(), Vec2::Zero(), 1.0, good));
  EXPECT_NO_THROW(LogCoshField(Mat2::Identity(), Vec2::Zero(), 1.0, {}));
}

}  // namespace
}  // namespace flockbox
