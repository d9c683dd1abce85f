// Active force-length curves: defining properties of each published curve.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/model/muscle_curves.hpp>

namespace trunkfes {
namespace {

TEST(ThelenCurve, GaussianShape) {
  const ThelenActiveForceLength f(0.45);
  EXPECT_DOUBLE_EQ(f.value(1.0), 1.0);
  EXPECT_NEAR(f.value(1.0 + std::sqrt(0.45)), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(f.value(1.0 - std::sqrt(0.45)), std::exp(-1.0), 1e-15);
}

TEST(DeGrooteFreglyCurve, PeakAndWidthScale) {
  const DeGrooteFreglyActiveForceLength f(1.0);
  // b11 was chosen so the curve equals 1 at the optimal length.
  EXPECT_NEAR(f.value(1.0), 1.0, 1e-6);
  // The curve peaks near l~ = 1: nothing nearby is clearly higher.
  for (double l = 0.9; l <= 1.1; l += 0.001) EXPECT_LT(f.value(l), 1.0 + 2e-3);
  EXPECT_LT(f.value(0.4), 0.15);
  EXPECT_LT(f.value(1.8), 0.15);
  // Widening by s maps l to 1 + s (l - 1).
  const DeGrooteFreglyActiveForceLength w(1.5);
  for (double l = 0.5; l < 1.6; l += 0.05) EXPECT_NEAR(w.value(1.0 + 1.5 * (l - 1.0)), f.value(l), 1e-14);
}

TEST(MillardCurve, KnotsPlateauAndSmoothness) {
  MillardActiveForceLengthParameters p;  // OpenSim defaults
  const MillardActiveForceLength f(p);
  EXPECT_NEAR(f.value(1.0), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.value(0.2), p.minimum_value);
  EXPECT_DOUBLE_EQ(f.value(2.5), p.minimum_value);
  EXPECT_NEAR(f.value(p.min_norm_active_fiber_length + 1e-12), p.minimum_value, 1e-9);
  EXPECT_NEAR(f.value(p.max_norm_active_fiber_length - 1e-12), p.minimum_value, 1e-9);
  // Peak at 1: the plateau slope goes to zero there.
  for (double l = 0.9; l <= 1.1; l += 0.002) EXPECT_LE(f.value(l), 1.0 + 1e-12);
  // The corners join with equal value and slope (C1 at every join).
  const auto joins = f.joins();
  ASSERT_EQ(joins.size(), 6u);
  EXPECT_DOUBLE_EQ(joins.front(), p.min_norm_active_fiber_length);
  EXPECT_DOUBLE_EQ(joins.back(), p.max_norm_active_fiber_length);
  const double e = 1e-7, h = 1e-9;
  for (std::size_t k = 1; k + 1 < joins.size(); ++k) {
    const double x = joins[k];
    EXPECT_NEAR(f.value(x - e), f.value(x + e), 1e-6) << x;
    const double left = (f.value(x - e) - f.value(x - e - h)) / h, right = (f.value(x + e + h) - f.value(x + e)) / h;
    EXPECT_NEAR(left, right, 1e-3 * std::max(1.0, std::abs(left))) << x;
  }
  // The shallow plateau below optimal length has the requested slope at its middle join.
  const double x1s = joins[2];
  EXPECT_NEAR((f.value(x1s + 1e-6) - f.value(x1s - 1e-6)) / 2e-6, p.shallow_ascending_slope, 1e-6);
  // Ascending limb rises, descending limb falls.
  EXPECT_LT(f.value(0.6), f.value(0.8));
  EXPECT_GT(f.value(1.2), f.value(1.5));
}

TEST(DelpCurve, KnotValuesAndZeroOutside) {
  const FunctionPtr f = delp_generic_active_force_length_function();
  EXPECT_NEAR(f->value(1.045), 0.993333, 1e-12);
  EXPECT_NEAR(f->value(0.86125), 0.95, 1e-12);
  EXPECT_NEAR(f->value(1.2175), 0.77, 1e-12);
  EXPECT_NEAR(f->value(0.3), 0.0, 1e-3);
  EXPECT_NEAR(f->value(1.7), 0.0, 1e-3);
  EXPECT_GT(f->value(1.0), 0.98);
}

}  // namespace
}  // namespace trunkfes
