#include "field/quadratic_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr int kPoints = 1000;

QuadraticField make_field() { return QuadraticField::from_axes(0.4, 2.5, 0.7, Vec2(1.5, -2.0)); }

std::string message_of(const Mat2& H) {
  try {
    QuadraticField f(H, Vec2::Zero());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(QuadraticField, FromAxesBuildsRotatedH) {
  const double th = 0.7;
  const QuadraticField f = make_field();
  // R diag(λ1, λ2) Rᵀ applied to the first axis returns λ1 times it.
  const Vec2 e1(std::cos(th), std::sin(th)), e2(-std::sin(th), std::cos(th));
  EXPECT_LT((f.H() * e1 - 0.4 * e1).norm(), 1e-14);
  EXPECT_LT((f.H() * e2 - 2.5 * e2).norm(), 1e-14);
  EXPECT_DOUBLE_EQ(f.H()(0, 1), f.H()(1, 0));
  EXPECT_NEAR(f.curvature_lower(), 0.8, 1e-14);
  EXPECT_NEAR(f.curvature_upper(), 5.0, 1e-14);
  EXPECT_EQ(f.source(), Vec2(1.5, -2.0));
}

TEST(QuadraticField, ValueAndGradientAtKnownPoints) {
  Mat2 H;
  H << 2.0, 0.5, 0.5, 1.0;
  const QuadraticField f(H, Vec2(1.0, 1.0));
  EXPECT_DOUBLE_EQ(f.value(Vec2(1.0, 1.0)), 0.0);
  EXPECT_EQ(f.gradient(Vec2(1.0, 1.0)), Vec2::Zero());
  // d = (1, 0): J = −2, ∇J = −2 (2, 0.5).
  EXPECT_DOUBLE_EQ(f.value(Vec2(2.0, 1.0)), -2.0);
  EXPECT_LT((f.gradient(Vec2(2.0, 1.0)) - Vec2(-4.0, -1.0)).norm(), 1e-15);
}

TEST(QuadraticField, DerivativesMatchCentralDifferences) {
  const QuadraticField f = make_field();
  Rng rng(12345);
  const double h = 1e-5;
  for (int k = 0; k < kPoints; ++k) {
    const Vec2 p(rng.uniform(-10, 10), rng.uniform(-10, 10));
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
  }
}

TEST(QuadraticField, CurvatureBoundsHold) {
  const QuadraticField f = make_field();
  Rng rng(7);
  for (int k = 0; k < kPoints; ++k) {
    const Vec2 p(rng.uniform(-50, 50), rng.uniform(-50, 50));
    Eigen::SelfAdjointEigenSolver<Mat2> es(-f.hessian(p));
    ASSERT_GE(es.eigenvalues()[0], f.curvature_lower() - 1e-12);
    ASSERT_LE(es.eigenvalues()[1], f.curvature_upper() + 1e-12);
    ASSERT_NEAR(es.eigenvalues()[0], f.curvature_lower(), 1e-12);  // tight for a quadratic
  }
}

TEST(QuadraticField, RejectsAsymmetricH) {
  Mat2 H;
  H << 1.0, 0.25, 0.75, 1.0;
  const std::string msg = message_of(H);
  EXPECT_NE(msg.find("symmetric"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.25"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.75"), std::string::npos) << msg;
}

TEST(QuadraticField, RejectsIndefiniteHWithEigenvalues) {
  Mat2 H;
  H << 1.0, 0.0, 0.0, -2.0;
  const std::string msg = message_of(H);
  EXPECT_NE(msg.find("positive definite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("eigenvalues -2 and 1"), std::string::npos) << msg;
  Mat2 Z = Mat2::Zero();
  EXPECT_NE(message_of(Z).find("eigenvalues 0 and 0"), std::string::npos) << message_of(Z);
  // A matrix with positive diagonal but negative determinant.
  Mat2 S;
  S << 1.0, 2.0, 2.0, 1.0;
  EXPECT_NE(message_of(S).find("eigenvalues -1 and 3"), std::string::npos) << message_of(S);
}

TEST(QuadraticField, RejectsNonFiniteAndBadAxes) {
  Mat2 H = Mat2::Identity();
  H(0, 0) = std::nan("");
  EXPECT_THROW(QuadraticField(H, Vec2::Zero()), std::invalid_argument);
  EXPECT_THROW(QuadraticField(Mat2::Identity(), Vec2(INFINITY, 0)), std::invalid_argument);
  EXPECT_THROW(QuadraticField::from_axes(-1.0, 1.0, 0.0, Vec2::Zero()), std::invalid_argument);
  EXPECT_THROW(QuadraticField::from_axes(1.0, 0.0, 0.0, Vec2::Zero()), std::invalid_argument);
  EXPECT_NO_THROW(QuadraticField(Mat2::Identity(), Vec2::Zero()));
}

TEST(QuadraticField, DescribeMentionsParameters) {
  const QuadraticField f(Mat2::Identity() * 3.0, Vec2(4.0, 5.0));
  const std::string d = f.describe();
  EXPECT_NE(d.find("QuadraticField"), std::string::npos);
  EXPECT_NE(d.find("[4, 5]"), std::string::npos) << d;
}

}  // namespace
}  // namespace flockbox
