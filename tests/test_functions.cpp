// OpenSim functions: analytic cases and finite-difference checks.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/model/functions.hpp>

namespace trunkfes {
namespace {

double cubic(double x) { return x * x * x - 2 * x * x + 0.5 * x + 1.0; }
double cubic_d(double x) { return 3 * x * x - 4 * x + 0.5; }

// The Forsythe-Malcolm-Moler end conditions match the third derivative of
// the cubic through the end four knots, so data from any cubic is reproduced
// exactly (a natural spline would not: its end curvature is forced to zero).
TEST(SimmSpline, ReproducesACubicExactly) {
  const std::vector<double> x = {-1.0, -0.6, -0.1, 0.3, 0.35, 0.9, 1.7};
  std::vector<double> y;
  for (double v : x) y.push_back(cubic(v));
  const SimmSpline s(x, y);
  for (double t = -1.0; t <= 1.7; t += 0.01) {
    EXPECT_NEAR(s.value(t), cubic(t), 1e-12) << t;
    EXPECT_NEAR(s.derivative(t), cubic_d(t), 1e-11) << t;
  }
}

TEST(SimmSpline, InterpolatesKnotsAndExtrapolatesLinearly) {
  const std::vector<double> x = {0.0, 0.5, 1.2, 2.0, 3.1};
  const std::vector<double> y = {0.3, -0.2, 0.9, 1.4, 0.1};
  const SimmSpline s(x, y);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(s.value(x[i]), y[i], 1e-14);
  // Outside: straight lines with the end slopes.
  const double b0 = s.derivative(0.0), bn = s.derivative(3.1);
  EXPECT_NEAR(s.value(-0.4), 0.3 - 0.4 * b0, 1e-14);
  EXPECT_NEAR(s.value(3.6), 0.1 + 0.5 * bn, 1e-14);
  EXPECT_DOUBLE_EQ(s.derivative(-1.0), b0);
  // Derivative equals the finite difference of the value; C1 at the knots.
  for (double t = 0.01; t < 3.1; t += 0.037) {
    const double h = 1e-6;
    EXPECT_NEAR(s.derivative(t), (s.value(t + h) - s.value(t - h)) / (2 * h), 1e-7) << t;
  }
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const double e = 1e-9;
    EXPECT_NEAR(s.derivative(x[i] - e), s.derivative(x[i] + e), 1e-6);
  }
}

TEST(SimmSpline, TwoAndThreePoints) {
  const SimmSpline line({1.0, 3.0}, {2.0, 6.0});
  EXPECT_DOUBLE_EQ(line.value(2.0), 4.0);
  EXPECT_DOUBLE_EQ(line.derivative(10.0), 2.0);
  EXPECT_DOUBLE_EQ(line.value(0.0), 0.0);
  // Three points on a line stay on it.
  const SimmSpline three({0.0, 1.0, 2.5}, {1.0, 3.0, 6.0});
  for (double t = -1; t < 4; t += 0.1) EXPECT_NEAR(three.value(t), 1.0 + 2.0 * t, 1e-12);
}

TEST(SimmSpline, RejectsBadKnots) {
  EXPECT_THROW(SimmSpline({0.0}, {1.0}), InputError);
  EXPECT_THROW(SimmSpline({0.0, 1.0}, {1.0}), InputError);
  EXPECT_THROW(SimmSpline({0.0, 2.0, 1.0}, {1.0, 2.0, 3.0}), InputError);
  EXPECT_THROW(SimmSpline({0.0, NAN}, {1.0, 2.0}), InputError);
}

TEST(NaturalCubicSpline, ZeroEndCurvatureAndInterpolation) {
  const std::vector<double> x = {0.0, 1.0, 2.0, 3.5, 4.0};
  const std::vector<double> y = {0.0, 1.0, 0.0, 2.0, 1.5};
  const NaturalCubicSpline s(x, y);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(s.value(x[i]), y[i], 1e-13);
  const double h = 1e-4;
  auto second = [&](double t) { return (s.value(t + h) - 2 * s.value(t) + s.value(t - h)) / (h * h); };
  EXPECT_NEAR(second(0.0 + 2 * h), 0.0, 1e-2);
  EXPECT_NEAR(second(4.0 - 2 * h), 0.0, 1e-2);
  for (double t = 0.05; t < 4.0; t += 0.1) EXPECT_NEAR(s.derivative(t), (s.value(t + 1e-6) - s.value(t - 1e-6)) / 2e-6, 1e-6);
}

TEST(OtherFunctions, ValuesAndDerivatives) {
  const PolynomialFunction p({2.0, -1.0, 0.5});  // 2x^2 - x + 0.5
  EXPECT_DOUBLE_EQ(p.value(3.0), 18 - 3 + 0.5);
  EXPECT_DOUBLE_EQ(p.derivative(3.0), 12 - 1);
  const LinearFunction l(7.1429, 0.2);
  EXPECT_DOUBLE_EQ(l.value(0.1), 7.1429 * 0.1 + 0.2);
  const MultiplierFunction m(std::make_shared<LinearFunction>(2.0, 1.0), -0.5);
  EXPECT_DOUBLE_EQ(m.value(3.0), -3.5);
  EXPECT_DOUBLE_EQ(m.derivative(3.0), -1.0);
  const SineFunction s(2.0, 3.0, 0.5, 1.0);
  EXPECT_NEAR(s.value(0.2), 2.0 * std::sin(0.6 + 0.5) + 1.0, 1e-15);
  EXPECT_NEAR(s.derivative(0.2), 6.0 * std::cos(1.1), 1e-15);
  const PiecewiseLinearFunction pl({0.0, 1.0, 3.0}, {0.0, 2.0, 1.0});
  EXPECT_DOUBLE_EQ(pl.value(0.5), 1.0);
  EXPECT_DOUBLE_EQ(pl.value(2.0), 1.5);
  EXPECT_DOUBLE_EQ(pl.derivative(2.0), -0.5);
  EXPECT_DOUBLE_EQ(pl.value(4.0), 0.5);  // extrapolates the last segment
  const ConstantFunction c(0.25);
  EXPECT_EQ(c.value(123.0), 0.25);
  EXPECT_EQ(c.derivative(1.0), 0.0);
}

}  // namespace
}  // namespace trunkfes
