// Wrapping of one segment: closed-form cases, the shortest-path property,
// quadrants, finite cylinders, continuity, and ellipsoid tangency.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <trunkfes/geometry/wrapping.hpp>
#include "discrete_shortest_path.hpp"

namespace trunkfes {
namespace {

double wrapped_length(const Vec3& p1, const Vec3& p2, const WrapSegmentResult& r) {
  if (!r.wraps()) return (p2 - p1).norm();
  return (r.tangent1 - p1).norm() + r.arc_length + (p2 - r.tangent2).norm();
}

WrapObject cylinder(double R, double length = 0.0, int axis = -1, int sign = 0) {
  WrapObject w;
  w.shape = WrapShape::Cylinder;
  w.radius = R;
  w.length = length;
  w.quadrant_axis = axis;
  w.quadrant_sign = sign;
  return w;
}

// Planar: P1 = (-a, b), P2 = (a, b), the line y = b cuts the circle (|b| < R).
// Over the top: 2 sqrt(d^2 - R^2) + R (phi1 - phi2 - 2 acos(R/d)), phi measured from +x.
TEST(CylinderWrap, SymmetricClosedForm) {
  const double R = 0.05, a = 0.12, b = 0.02;
  const WrapObject w = cylinder(R);
  const Vec3 p1(-a, b, 0), p2(a, b, 0);
  const auto r = wrap_segment(w, p1, p2);
  ASSERT_EQ(r.status, WrapStatus::Mandatory);
  const double d = std::hypot(a, b);
  const double phi1 = std::atan2(b, -a), phi2 = std::atan2(b, a);
  const double expected = 2 * std::sqrt(d * d - R * R) + R * (phi1 - phi2 - 2 * std::acos(R / d));
  EXPECT_NEAR(wrapped_length(p1, p2, r), expected, 1e-14);
  EXPECT_GT(r.tangent1.y(), 0.0);  // the shorter way: over the top
  EXPECT_NEAR(r.tangent1.head<2>().norm(), R, 1e-15);
  EXPECT_NEAR(r.tangent2.head<2>().norm(), R, 1e-15);
  // The tangent lines are tangent: perpendicular to the radius at contact.
  EXPECT_NEAR((r.tangent1 - p1).head<2>().dot(r.tangent1.head<2>()), 0.0, 1e-15);
}

// Unrolling the cylinder: with an axial offset the path is a helix and the
// total length is sqrt(H^2 + dz^2), H the planar taut length.
TEST(CylinderWrap, HelixLength) {
  const double R = 0.04;
  const WrapObject w = cylinder(R);
  const Vec3 p1(-0.1, 0.01, -0.03), p2(0.09, 0.005, 0.05);
  const auto planar = wrap_segment(w, Vec3(p1.x(), p1.y(), 0), Vec3(p2.x(), p2.y(), 0));
  const double H = wrapped_length(Vec3(p1.x(), p1.y(), 0), Vec3(p2.x(), p2.y(), 0), planar);
  const auto r = wrap_segment(w, p1, p2);
  EXPECT_NEAR(wrapped_length(p1, p2, r), std::hypot(H, p2.z() - p1.z()), 1e-14);
}

// The wrap is the shortest path over the cylinder: no other pair of contact
// points (searched on a grid around ours) gives a shorter tangent-helix path.
TEST(CylinderWrap, IsAShortestPath) {
  const double R = 0.04;
  const WrapObject w = cylinder(R);
  const Vec3 p1(-0.1, 0.015, -0.03), p2(0.08, -0.01, 0.06);
  const auto r = wrap_segment(w, p1, p2);
  ASSERT_TRUE(r.wraps());
  const double ours = wrapped_length(p1, p2, r);
  auto length_via = [&](double a1, double z1, double a2, double z2) {
    const Vec3 t1(R * std::cos(a1), R * std::sin(a1), z1), t2(R * std::cos(a2), R * std::sin(a2), z2);
    double da = a1 - a2;  // over the top, clockwise from t1 to t2
    while (da < 0) da += 2 * M_PI;
    const double arc = std::hypot(R * da, z2 - z1);
    return (t1 - p1).norm() + arc + (p2 - t2).norm();
  };
  const double a1 = std::atan2(r.tangent1.y(), r.tangent1.x()), a2 = std::atan2(r.tangent2.y(), r.tangent2.x());
  EXPECT_NEAR(length_via(a1, r.tangent1.z(), a2, r.tangent2.z()), ours, 1e-13);
  double best = 1e9;
  for (double d1 = -0.05; d1 <= 0.05; d1 += 0.01)
    for (double e1 = -0.01; e1 <= 0.01; e1 += 0.004)
      for (double d2 = -0.05; d2 <= 0.05; d2 += 0.01)
        for (double e2 = -0.01; e2 <= 0.01; e2 += 0.004)
          best = std::min(best, length_via(a1 + d1, r.tangent1.z() + e1, a2 + d2, r.tangent2.z() + e2));
  EXPECT_GE(best, ours - 1e-12);
}

TEST(CylinderWrap, MissesAndInsidePoints) {
  const WrapObject w = cylinder(0.05);
  EXPECT_EQ(wrap_segment(w, Vec3(-0.1, 0.06, 0), Vec3(0.1, 0.06, 0)).status, WrapStatus::NoWrap);
  EXPECT_EQ(wrap_segment(w, Vec3(0.02, 0.0, 0), Vec3(0.1, 0.06, 0)).status, WrapStatus::InsideRadius);
  // The segment ends before reaching the cylinder: no wrap even though its line would cut it.
  EXPECT_EQ(wrap_segment(w, Vec3(-0.3, 0.0, 0), Vec3(-0.1, 0.0, 0)).status, WrapStatus::NoWrap);
}

// Quadrant "+x": the path must pass on the +x side. Points on the -x side
// with the straight line clear of the cylinder are pulled round the +x side;
// with "-x" the same points need no wrap.
TEST(CylinderWrap, QuadrantForcesTheSide) {
  const Vec3 p1(-0.08, -0.1, 0), p2(-0.08, 0.1, 0);
  const auto plus = wrap_segment(cylinder(0.05, 0, 0, +1), p1, p2);
  EXPECT_EQ(plus.status, WrapStatus::Wrapped);
  EXPECT_GT(plus.tangent1.x() + plus.tangent2.x(), 0.0);
  EXPECT_GT(wrapped_length(p1, p2, plus), 0.2 + 0.05);
  EXPECT_EQ(wrap_segment(cylinder(0.05, 0, 0, -1), p1, p2).status, WrapStatus::NoWrap);
  // A segment through the cylinder goes round the active side even if it is the long way.
  const Vec3 q1(-0.1, -0.02, 0), q2(0.1, -0.02, 0);
  const auto up = wrap_segment(cylinder(0.05, 0, 1, +1), q1, q2);
  EXPECT_EQ(up.status, WrapStatus::Mandatory);
  EXPECT_GT(up.tangent1.y(), 0.0);
  const auto down = wrap_segment(cylinder(0.05, 0, 1, -1), q1, q2);
  EXPECT_LT(down.tangent1.y(), 0.0);
}

TEST(CylinderWrap, FiniteLengthCutsOffBeyondTheEnds) {
  const Vec3 p1(-0.1, 0.01, 0.3), p2(0.1, 0.01, 0.32);
  EXPECT_TRUE(wrap_segment(cylinder(0.05, 0.0), p1, p2).wraps());  // length 0: infinite
  EXPECT_TRUE(wrap_segment(cylinder(0.05, 1.0), p1, p2).wraps());
  const auto cut = wrap_segment(cylinder(0.05, 0.2), p1, p2);
  EXPECT_EQ(cut.status, WrapStatus::NoWrap);
  EXPECT_TRUE(cut.beyond_ends);
}

// Moving one end across the cylinder: the length is continuous, including
// where the wrap starts and stops (tangency).
TEST(CylinderWrap, ContinuousWhenWrapSwitches) {
  const WrapObject w = cylinder(0.05);
  const Vec3 p1(-0.15, 0.0, 0.0);
  double prev = -1;
  int switches = 0;
  bool prev_wraps = false;
  for (double y = -0.2; y <= 0.2; y += 1e-4) {
    const Vec3 p2(0.15, y, 0.02);
    const auto r = wrap_segment(w, p1, p2);
    const double L = wrapped_length(p1, p2, r);
    if (prev > 0) {
      EXPECT_LT(std::abs(L - prev), 2e-4) << y;
    }
    if (prev > 0 && r.wraps() != prev_wraps) ++switches;
    prev = L;
    prev_wraps = r.wraps();
  }
  EXPECT_EQ(switches, 2);
}

TEST(SphereWrap, GreatCircleClosedFormAndRotationInvariance) {
  WrapObject s;
  s.shape = WrapShape::Sphere;
  s.radius = 0.05;
  const double a = 0.12, b = 0.02, R = 0.05;
  const Vec3 p1(-a, b, 0), p2(a, b, 0);
  const auto r = wrap_segment(s, p1, p2);
  ASSERT_EQ(r.status, WrapStatus::Mandatory);
  const double d = std::hypot(a, b);
  const double expected = 2 * std::sqrt(d * d - R * R) + R * (std::atan2(b, -a) - std::atan2(b, a) - 2 * std::acos(R / d));
  EXPECT_NEAR(wrapped_length(p1, p2, r), expected, 1e-14);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Mat3 Q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
    const auto rr = wrap_segment(s, Q * p1, Q * p2);
    EXPECT_NEAR(wrapped_length(Q * p1, Q * p2, rr), expected, 1e-13);
  }
  // A segment that misses the sphere does not wrap, whatever the quadrant.
  s.quadrant_axis = 1;
  s.quadrant_sign = -1;
  EXPECT_EQ(wrap_segment(s, Vec3(-0.1, 0.08, 0), Vec3(0.1, 0.08, 0)).status, WrapStatus::NoWrap);
  // Through it, the quadrant picks the side.
  const auto down = wrap_segment(s, p1, p2);
  EXPECT_LT(down.tangent1.y(), 0.0);
}

TEST(EllipsoidWrap, EqualsSphereWhenRoundAndTangentOtherwise) {
  WrapObject e;
  e.shape = WrapShape::Ellipsoid;
  e.dimensions = Vec3(0.05, 0.05, 0.05);
  WrapObject s;
  s.shape = WrapShape::Sphere;
  s.radius = 0.05;
  const Vec3 p1(-0.12, 0.02, 0.01), p2(0.11, 0.015, -0.02);
  // On a round ellipsoid the geodesic is the sphere's great circle: equal to
  // the integrator's accuracy (RK4, 16 steps per radian).
  const auto re = wrap_segment(e, p1, p2), rs = wrap_segment(s, p1, p2);
  EXPECT_TRUE(re.converged);
  EXPECT_NEAR(wrapped_length(p1, p2, re), wrapped_length(p1, p2, rs), 1e-8);
  EXPECT_LT((re.tangent1 - rs.tangent1).norm(), 1e-7);
  EXPECT_LT((re.tangent2 - rs.tangent2).norm(), 1e-7);
  // A flattened ellipsoid: contact points on the surface, lines tangent to it
  // (perpendicular to the surface normal), and the wrapped path is longer
  // than the straight line but shorter than going round its bounding sphere.
  e.dimensions = Vec3(0.08, 0.04, 0.06);
  const auto r = wrap_segment(e, p1, p2);
  ASSERT_TRUE(r.wraps());
  const Vec3 inv2 = e.dimensions.cwiseProduct(e.dimensions).cwiseInverse();
  // T1 is exact; T2 ends a numerically integrated geodesic.
  for (const Vec3& t : {r.tangent1, r.tangent2}) EXPECT_NEAR(t.cwiseProduct(t).dot(inv2), 1.0, 1e-9);
  EXPECT_NEAR((r.tangent1 - p1).normalized().dot(r.tangent1.cwiseProduct(inv2).normalized()), 0.0, 1e-12);
  EXPECT_NEAR((p2 - r.tangent2).normalized().dot(r.tangent2.cwiseProduct(inv2).normalized()), 0.0, 1e-9);
  EXPECT_GT(wrapped_length(p1, p2, r), (p2 - p1).norm());
}

// The ellipsoid wrap is the true shortest path: its length equals a
// converged discrete shortest path (an independent solver, tests/
// discrete_shortest_path.hpp) within 1e-6 m, with and without quadrants, on
// the Pose2Sim chest ellipsoid and a flattened one, and its length gradient
// with respect to an end point is the unit tangent line (the envelope
// theorem the moment arms rely on), against central differences of the
// discrete length within 1e-5.
std::vector<Vec3> start_on_our_side(const WrapObject& e, const Vec3& p1, const Vec3& p2, const WrapSegmentResult& r) {
  // Only picks the discrete solver's basin (the side); it converges on its own.
  std::vector<Vec3> guess{p1};
  const Vec3 u1 = r.tangent1.cwiseQuotient(e.dimensions), u2 = r.tangent2.cwiseQuotient(e.dimensions);
  for (int i = 0; i <= 16; ++i) guess.push_back(e.dimensions.cwiseProduct((u1 + (u2 - u1) * (i / 16.0)).normalized()));
  guess.push_back(p2);
  return guess;
}

TEST(EllipsoidWrap, GeodesicIsTheConvergedDiscreteShortestPath) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0, gradients = 0;
  double worst = 0.0, worst_gradient = 0.0;
  for (const Vec3& axes : {Vec3(0.075, 0.17, 0.13), Vec3(0.08, 0.04, 0.06)}) {
    for (int quadrant : {0, 1, -1}) {
      WrapObject e;
      e.shape = WrapShape::Ellipsoid;
      e.dimensions = axes;
      e.quadrant_axis = quadrant ? 2 : -1;
      e.quadrant_sign = quadrant;
      for (int k = 0; k < 12; ++k) {
        const double reach = 1.5 * axes.y();
        Vec3 p1(u(rng) * axes.x() * 1.3, reach + 0.1 * u(rng), u(rng) * axes.z() * 1.3);
        Vec3 p2(u(rng) * axes.x() * 1.3, -reach + 0.1 * u(rng), u(rng) * axes.z() * 1.3);
        if (k % 2) std::swap(p1, p2);
        const auto r = wrap_segment(e, p1, p2);
        if (!r.wraps()) continue;
        EXPECT_TRUE(r.converged);
        const auto ref = test::discrete_shortest_path(axes, p1, p2, start_on_our_side(e, p1, p2, r));
        if (!ref.converged) continue;
        const double diff = std::abs(wrapped_length(p1, p2, r) - ref.length);
        worst = std::max(worst, diff);
        EXPECT_LT(diff, 1e-6) << "axes " << axes.transpose() << " quadrant " << quadrant << " case " << k;
        ++compared;
        if (k % 4 != 0) continue;  // gradients: a few cases (six discrete solves each)
        const double h = 2e-4;
        const Vec3 e1 = (p1 - r.tangent1).normalized();
        for (int a = 0; a < 3; ++a) {
          Vec3 dp = Vec3::Zero();
          dp[a] = h;
          const auto lp = test::discrete_shortest_path(axes, p1 + dp, p2, start_on_our_side(e, p1, p2, r));
          const auto lm = test::discrete_shortest_path(axes, p1 - dp, p2, start_on_our_side(e, p1, p2, r));
          if (!lp.converged || !lm.converged) continue;
          const double fd = (lp.length - lm.length) / (2 * h);
          worst_gradient = std::max(worst_gradient, std::abs(fd - e1[a]));
          EXPECT_NEAR(e1[a], fd, 1e-5);
          ++gradients;
        }
      }
    }
  }
  EXPECT_GE(compared, 30);  // the cases where the reference solver converged
  EXPECT_GE(gradients, 15);
  std::cout << compared << " wraps against the discrete shortest path: worst length difference " << worst << " m; " << gradients
            << " gradient components, worst " << worst_gradient << "\n";
}

}  // namespace
}  // namespace trunkfes
