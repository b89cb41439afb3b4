// make_field: the scenario's field spec becomes the field it names, with its source and curvature bounds.
#include "scenario/field_factory.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace flockbox;

TEST(FieldFactory, QuadraticSpecGivesItsField) {
  FieldSpec s;
  s.type = "quadratic";
  s.H << 1.0, 0.2, 0.2, 0.5;
  s.center = Vec2(1.0, -2.0);
  const auto f = make_field(s);
  EXPECT_EQ(f->source(), s.center);
  const Vec2 p(3.0, 1.0);
  const Vec2 d = p - s.center;
  EXPECT_NEAR(f->value(p), -d.dot(s.H * d), 1e-12);
  const Vec2 g = f->gradient(p), want = -2.0 * s.H * d;
  EXPECT_NEAR((g - want).norm(), 0.0, 1e-12);
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(s.H);
  EXPECT_NEAR(f->curvature_upper(), 2.0 * eig.eigenvalues().maxCoeff(), 1e-12);
  EXPECT_NEAR(f->curvature_lower(), 2.0 * eig.eigenvalues().minCoeff(), 1e-12);
}

TEST(FieldFactory, LogCoshSpecGivesADifferentFieldWithTheSameSource) {
  FieldSpec s;
  s.type = "log_cosh";
  s.beta = 0.5;
  s.terms = {{Vec2(1.0, 0.0), 1.0}};  // one term, in place of the two defaults
  const auto f = make_field(s);
  FieldSpec q = s;
  q.type = "quadratic";
  const auto g = make_field(q);
  EXPECT_EQ(f->source(), g->source());
  // J = quadratic − β Σ s log cosh(wᵀ(p−c)/s): below the quadratic bowl by exactly the ridge term.
  const Vec2 p(2.0, 1.0);
  EXPECT_NEAR(f->value(p), g->value(p) - 0.5 * std::log(std::cosh(2.0)), 1e-12);
  EXPECT_GE(f->curvature_upper(), f->curvature_lower());
}
