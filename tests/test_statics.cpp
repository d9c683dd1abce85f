// Gravity and point-load generalized forces, musculotendon state, passive moments.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/statics/passive_moments.hpp>
#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

double potential_energy(const Model& m, const KinematicsWorkspace& d) {
  double V = 0.0;
  for (std::size_t b = 1; b < m.bodies.size(); ++b)
    V -= m.bodies[b].mass * m.gravity.dot(d.body_in_ground[b].apply(m.bodies[b].mass_center));
  return V;
}

// Q = -dV/dq, joint-level (each coordinate alone) and generalized (couplers on).
TEST(Gravity, EqualsMinusPotentialGradient) {
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  PoseWorkspace ws = make_pose_workspace(m);
  ws.kin.q = {0.3, 0.9, 0.6, -0.9, 0.25, -0.15, 0, 0};
  apply_couplers(m, ws.kin.q);
  evaluate_pose(m, ws);
  KinematicsWorkspace d = make_kinematics_workspace(m);
  const double h = 1e-6;
  for (std::size_t k = 0; k < ws.kin.q.size(); ++k) {
    double V[2];
    for (int s = 0; s < 2; ++s) {
      d.q = ws.kin.q;
      d.q[k] += s == 0 ? h : -h;
      compute_kinematics(m, d, KinematicsLevel::Poses);
      V[s] = potential_energy(m, d);
    }
    EXPECT_NEAR(ws.gravity_joint_level[static_cast<Eigen::Index>(k)], -(V[0] - V[1]) / (2 * h), 1e-6) << m.coordinates[k].name;
  }
  for (std::size_t j = 0; j < ws.free.size(); ++j) {
    double V[2];
    for (int s = 0; s < 2; ++s) {
      d.q = ws.kin.q;
      d.q[ws.free[j]] += s == 0 ? h : -h;
      apply_couplers(m, d.q);
      compute_kinematics(m, d, KinematicsLevel::Poses);
      V[s] = potential_energy(m, d);
    }
    EXPECT_NEAR(ws.gravity_generalized[static_cast<Eigen::Index>(j)], -(V[0] - V[1]) / (2 * h), 1e-6);
  }
}

TEST(Gravity, PendulumClosedForm) {
  // One body of mass m, centre of mass at distance l below a pin about z.
  Model m;
  m.source_file = "pendulum";
  m.bodies = {Body{"ground"}, Body{"bob", 2.5, Vec3(0, -0.4, 0)}};
  Joint j;
  j.name = "pin";
  j.parent_body = 0;
  j.child_body = 1;
  j.rotation[0] = {Vec3::UnitZ(), std::make_shared<LinearFunction>(1.0, 0.0), 0};
  j.coordinates = {0};
  m.joints = {j};
  m.bodies[1].parent_joint = 0;
  m.coordinates = {Coordinate{"theta", 0}};
  compute_tree_structure(m);
  PoseWorkspace ws = make_pose_workspace(m);
  for (double th : {-1.0, 0.0, 0.5, 2.0}) {
    ws.kin.q = {th};
    evaluate_pose(m, ws);
    EXPECT_NEAR(ws.gravity_generalized[0], -2.5 * 9.80665 * 0.4 * std::sin(th), 1e-12);
    // A downward point load F at distance r on the body: moment -F r sin(theta).
    const Vec3 x = ws.kin.body_in_ground[1].apply(Vec3(0, -0.6, 0));
    const Eigen::VectorXd Q = point_force_generalized_force(m, ws.kin, 1, x, Vec3(0, -10.0, 0));
    EXPECT_NEAR(Q[0], -10.0 * 0.6 * std::sin(th), 1e-12);
  }
}

TEST(Musculotendon, ConstantThicknessPennation) {
  Muscle mu;
  mu.max_isometric_force = 1000.0;
  mu.optimal_fiber_length = 0.1;
  mu.tendon_slack_length = 0.2;
  mu.pennation_angle_at_optimal = 0.3;
  mu.active_force_length = std::make_shared<ThelenActiveForceLength>(0.45);
  // At l_mt = lst + l0 cos(alpha0) the fibre is at optimal length and angle.
  const auto s = musculotendon_state(mu, 0.2 + 0.1 * std::cos(0.3));
  EXPECT_NEAR(s.fiber_length, 0.1, 1e-15);
  EXPECT_NEAR(s.pennation_angle, 0.3, 1e-14);
  EXPECT_NEAR(s.max_active_force, 1000.0 * std::cos(0.3), 1e-10);
  // Longer: width l0 sin(alpha0) stays constant.
  const auto t = musculotendon_state(mu, 0.35);
  EXPECT_NEAR(t.fiber_length * std::sin(t.pennation_angle), 0.1 * std::sin(0.3), 1e-15);
  EXPECT_NEAR(t.fiber_length * std::cos(t.pennation_angle), 0.15, 1e-15);
  EXPECT_NEAR(t.max_active_force,
              1000.0 * std::exp(-std::pow(t.normalized_fiber_length - 1, 2) / 0.45) * std::cos(t.pennation_angle), 1e-9);
  // Shorter than the tendon: no force along the line.
  EXPECT_EQ(musculotendon_state(mu, 0.15).max_active_force, 0.0);
  // Without pennation the fibre is the musculotendon length minus the tendon.
  mu.pennation_angle_at_optimal = 0.0;
  EXPECT_NEAR(musculotendon_state(mu, 0.31).fiber_length, 0.11, 1e-15);
}

TEST(PassiveMoments, HipDoubleExponential) {
  const auto nd = hip_passive_non_disabled();
  const auto sci = hip_passive_sci();
  EXPECT_NEAR(nd.moment(0.0, 0.0), 13.0 - 6.3, 1e-12);
  EXPECT_NEAR(sci.moment(0.0, 0.0), 22.0 - 0.83, 1e-12);
  const double th = 64.0 * M_PI / 180.0, knee = th;
  EXPECT_NEAR(nd.moment(th, knee), 13 * std::exp(-0.87 * th + 0.51 * knee) - 6.3 * std::exp(1.3 * th - 0.65 * knee), 1e-12);
  EXPECT_NEAR(sci.d_moment_d_hip(0.5, 1.0), (sci.moment(0.5 + 1e-6, 1.0) - sci.moment(0.5 - 1e-6, 1.0)) / 2e-6, 1e-6);
  EXPECT_EQ(hip_passive_by_name("sci").a1, 22.0);
  EXPECT_THROW(hip_passive_by_name("nonsense"), InputError);
}

TEST(PassiveMoments, LumbosacralNeutralZone) {
  const auto p = lumbosacral_passive_default();
  const double deg = M_PI / 180.0;
  EXPECT_EQ(p.flexion.moment(2.9 * deg), 0.0);
  EXPECT_EQ(p.flexion.moment(-2.9 * deg), 0.0);
  EXPECT_NEAR(p.flexion.moment(5.0 * deg), -2.0 * 1.0, 1e-12);   // 2 deg past the zone, 1.0 N m/deg
  EXPECT_NEAR(p.flexion.moment(-5.0 * deg), 2.0 * 1.28, 1e-12);  // extension: 1.28 N m/deg
  EXPECT_NEAR(p.lateral_bend.moment(2.8 * deg), -7.69, 1e-12);
  EXPECT_NEAR(p.axial_twist.moment(-1.7 * deg), 1.82, 1e-12);
  EXPECT_NEAR(p.flexion.moment(3.0 * deg + 1e-12), 0.0, 1e-9);  // continuous at the zone edge
}

}  // namespace
}  // namespace trunkfes

namespace trunkfes {
namespace {

// Muscles that do nothing at the default pose are named. A path whose two ends meet at
// the default pose (on different bodies, so the file-level checks pass) and a muscle with no
// moment arm about any free coordinate (here: every coordinate it crosses locked).
TEST(DefaultPoseWarnings, NearZeroPathsAndNoMomentArms) {
  Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  EXPECT_TRUE(default_pose_muscle_warnings(m).empty());
  const int hip_flexor = m.find_muscle("hip_flexor");
  Muscle& mu = m.muscles[static_cast<std::size_t>(hip_flexor)];
  ASSERT_GE(mu.points.size(), 2u);
  mu.points = {mu.points.front(), mu.points.back()};
  mu.wraps.clear();
  ASSERT_NE(mu.points[0].body, mu.points[1].body);
  ASSERT_NE(mu.points[1].kind, PathPointKind::Moving);
  KinematicsWorkspace kin = make_kinematics_workspace(m);
  kin.q = m.default_coordinates();
  compute_kinematics(m, kin, KinematicsLevel::Poses);
  const Vec3 start = kin.body_in_ground[mu.points[0].body].apply(mu.points[0].frame.apply(mu.points[0].location));
  PathPoint& end = mu.points[1];
  end.location = end.frame.inverse().apply(kin.body_in_ground[end.body].inverse().apply(start + Vec3(0, 2e-4, 0)));
  std::vector<std::string> w = default_pose_muscle_warnings(m);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("muscle 'hip_flexor': path length 0.2"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("mm at the default pose (near zero)"), std::string::npos) << w[0];
  // The quadriceps crosses the hip and knee only: with those locked its length cannot change.
  Model locked = read_osim_file(test::test_data("toy_leg.osim").string());
  for (const char* c : {"hip_flexion", "knee_angle"})
    locked.coordinates[static_cast<std::size_t>(locked.find_coordinate(c))].locked = true;
  w = default_pose_muscle_warnings(locked);
  bool quad = false;
  for (const auto& s : w)
    quad = quad || s == "muscle 'quad': no moment arm about any free coordinate at the default pose (all below 1 micrometre)";
  EXPECT_TRUE(quad) << (w.empty() ? "no warning" : w[0]);
}

}  // namespace
}  // namespace trunkfes
