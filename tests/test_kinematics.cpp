// Forward kinematics and coordinate Jacobians: analytic chains and finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/geometry/muscle_geometry.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

Model two_link_arm(double L1, double L2) {
  Model m;
  m.source_file = "two_link_arm";
  m.bodies = {Body{"ground"}, Body{"upper", 2.0, Vec3(0, -L1 / 2, 0)}, Body{"fore", 1.0, Vec3(0, -L2 / 2, 0)}};
  auto id = std::make_shared<LinearFunction>(1.0, 0.0);
  Joint shoulder;
  shoulder.name = "shoulder";
  shoulder.type = "PinJoint";
  shoulder.parent_body = 0;
  shoulder.child_body = 1;
  shoulder.rotation[0] = {Vec3::UnitZ(), id, 0};
  shoulder.coordinates = {0};
  Joint elbow = shoulder;
  elbow.name = "elbow";
  elbow.parent_body = 1;
  elbow.child_body = 2;
  elbow.parent_offset.p = Vec3(0, -L1, 0);
  elbow.rotation[0] = {Vec3::UnitZ(), id, 1};
  elbow.coordinates = {1};
  m.joints = {shoulder, elbow};
  m.bodies[1].parent_joint = 0;
  m.bodies[2].parent_joint = 1;
  m.coordinates = {Coordinate{"q1", 0}, Coordinate{"q2", 1}};
  validate(m);
  compute_tree_structure(m);
  return m;
}

TEST(Kinematics, TwoLinkArmMatchesClosedForm) {
  const double L1 = 0.3, L2 = 0.25;
  const Model m = two_link_arm(L1, L2);
  KinematicsWorkspace d = make_kinematics_workspace(m);
  for (double q1 : {-1.0, 0.0, 0.4, 2.0})
    for (double q2 : {-0.7, 0.0, 1.3}) {
      d.q = {q1, q2};
      compute_kinematics(m, d);
      const Vec3 tip = d.body_in_ground[2].apply(Vec3(0, -L2, 0));
      EXPECT_NEAR(tip.x(), L1 * std::sin(q1) + L2 * std::sin(q1 + q2), 1e-15);
      EXPECT_NEAR(tip.y(), -L1 * std::cos(q1) - L2 * std::cos(q1 + q2), 1e-15);
      // d tip / d q1 = z x tip; d tip / d q2 = z x (tip - elbow)
      const Vec3 elbow = d.body_in_ground[1].apply(Vec3(0, -L1, 0));
      EXPECT_TRUE(point_jacobian_column(d, tip, 0).isApprox(Vec3::UnitZ().cross(tip), 1e-14));
      EXPECT_TRUE(point_jacobian_column(d, tip, 1).isApprox(Vec3::UnitZ().cross(tip - elbow), 1e-14));
    }
}

TEST(Kinematics, CustomJointRotationsAreBodyFixedXYZ) {
  Model m;
  m.source_file = "gimbal";
  m.bodies = {Body{"ground"}, Body{"b", 1.0}};
  Joint j;
  j.name = "gimbal";
  j.parent_body = 0;
  j.child_body = 1;
  auto id = std::make_shared<LinearFunction>(1.0, 0.0);
  j.rotation = {TransformAxis{Vec3::UnitX(), id, 0}, TransformAxis{Vec3::UnitY(), id, 1}, TransformAxis{Vec3::UnitZ(), id, 2}};
  j.translation[0] = {Vec3(1, 1, 0).normalized(), std::make_shared<LinearFunction>(0.5, 0.1), 0};
  j.coordinates = {0, 1, 2};
  m.joints = {j};
  m.bodies[1].parent_joint = 0;
  m.coordinates = {Coordinate{"a", 0}, Coordinate{"b", 0}, Coordinate{"c", 0}};
  compute_tree_structure(m);
  KinematicsWorkspace d = make_kinematics_workspace(m);
  d.q = {0.3, -0.8, 1.1};
  compute_kinematics(m, d);
  const Mat3 expected = rotation_body_fixed_xyz(Vec3(0.3, -0.8, 1.1));
  EXPECT_TRUE(d.body_in_ground[1].R.isApprox(expected, 1e-15));
  // Translation along the (normalized) axis in the parent frame, not rotated.
  EXPECT_TRUE(d.body_in_ground[1].p.isApprox(Vec3(1, 1, 0).normalized() * (0.5 * 0.3 + 0.1), 1e-15));
}

// Every body point's Jacobian column equals the central difference of its
// position, in a model with splines, offsets and non-trivial axes; the coordinates the tree
// structure says do not move a body leave it still.
TEST(Kinematics, JacobiansMatchFiniteDifferences) {
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  KinematicsWorkspace d = make_kinematics_workspace(m), dp = d, dm = d;
  d.q = {0.2, 0.9, 0.7, -1.1, 0.3, -0.2, -0.15, 0.1};
  compute_kinematics(m, d);
  const Vec3 local(0.03, -0.12, 0.05);
  const double h = 1e-6;
  for (std::size_t k = 0; k < d.q.size(); ++k) {
    dp.q = d.q;
    dm.q = d.q;
    dp.q[k] += h;
    dm.q[k] -= h;
    compute_kinematics(m, dp, KinematicsLevel::Poses);
    compute_kinematics(m, dm, KinematicsLevel::Poses);
    for (std::size_t b = 1; b < m.bodies.size(); ++b) {
      const Vec3 x = d.body_in_ground[b].apply(local);
      const Vec3 fd = (dp.body_in_ground[b].apply(local) - dm.body_in_ground[b].apply(local)) / (2 * h);
      const bool moves = coordinate_moves_body(m, static_cast<int>(k), static_cast<int>(b));
      const Vec3 analytic = moves ? point_jacobian_column(d, x, static_cast<Eigen::Index>(k)) : Vec3::Zero();
      EXPECT_LT((analytic - fd).norm(), 1e-9) << m.bodies[b].name << " wrt " << m.coordinates[k].name;
      if (!moves) {
        EXPECT_EQ(fd.norm(), 0.0) << m.bodies[b].name << " moved by " << m.coordinates[k].name;
      }
    }
  }
}

// Data made for another model, a coordinate or body index outside the model: an error naming the
// stage and both sizes, never a read past the end (as Pinocchio's model.check(data)).
TEST(Kinematics, DataForAnotherModelIsRefused) {
  const Model toy = read_osim_file(test::test_data("toy_leg.osim").string());
  const Model seated = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  KinematicsWorkspace kin = make_kinematics_workspace(toy);
  MuscleGeometryWorkspace geometry = make_muscle_geometry_workspace(toy);
  auto message = [](const auto& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string sizes = "(model '" + seated.name + "': " + std::to_string(seated.coordinates.size()) + " coordinates, " +
                            std::to_string(seated.bodies.size()) + " bodies; workspace: q of " +
                            std::to_string(toy.coordinates.size()) + " values";
  EXPECT_NE(message([&] {
              compute_kinematics(seated, kin);
            }).find("compute_kinematics: the kinematics workspace was not made for this model " + sizes),
            std::string::npos);
  EXPECT_NE(
      message([&] { compute_muscle_geometry(seated, kin, geometry); }).find("compute_muscle_geometry: the kinematics workspace"),
      std::string::npos);
  KinematicsWorkspace right = make_kinematics_workspace(seated);
  compute_kinematics(seated, right);
  EXPECT_NE(message([&] { compute_muscle_geometry(seated, right, geometry); }).find("the muscle geometry workspace was not made"),
            std::string::npos);
  kin.q.push_back(0.0);  // a wrong-length coordinate vector on its own model
  EXPECT_NE(message([&] { compute_kinematics(toy, kin); }).find("q of " + std::to_string(toy.coordinates.size() + 1)),
            std::string::npos);
  MusclePath path;
  EXPECT_NE(message([&] { compute_path(seated, right, 36, path); }).find("muscle index 36 outside the model's 36 muscles"),
            std::string::npos);
  EXPECT_NE(message([&] {
              set_coordinates(seated, right, {{23, 0.0}});
            }).find("coordinate index 23 outside 0-22"),
            std::string::npos);
  const int nb = static_cast<int>(seated.bodies.size());
  EXPECT_NE(message([&] {
              point_force_generalized_force(seated, right, nb, Vec3::Zero(), Vec3::UnitX());
            }).find("body " + std::to_string(nb) + " outside"),
            std::string::npos);
  // A model built by hand without its tree structure, or one coordinate moving two joints.
  Model by_hand = two_link_arm(0.3, 0.2);
  by_hand.body_coordinates.clear();
  EXPECT_NE(message([&] { compute_kinematics(by_hand, right); }).find("no tree structure"), std::string::npos);
  Model twice = two_link_arm(0.3, 0.2);
  twice.joints[1].rotation[0].coordinate = 0;
  EXPECT_NE(message([&] { validate(twice); }).find("coordinate 'q1' moves two joints ('shoulder' and 'elbow')"),
            std::string::npos);
  // The same calls with data for their own model work.
  MuscleGeometryWorkspace own = make_muscle_geometry_workspace(seated);
  EXPECT_EQ(message([&] { compute_muscle_geometry(seated, right, own); }), "no error");
}

TEST(Couplers, ValuesAndJacobian) {
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  std::vector<double> q = m.default_coordinates();
  const int lf = m.find_coordinate("lumbar_flexion"), tf = m.find_coordinate("thoracic_flexion");
  const int lb = m.find_coordinate("lumbar_bending"), tb = m.find_coordinate("thoracic_bending");
  q[lf] = 0.4;
  q[lb] = 0.2;
  apply_couplers(m, q);
  EXPECT_DOUBLE_EQ(q[tf], -0.5 * 0.4);
  // thoracic_bending = 1.5 * SimmSpline(lumbar_bending); spline through (-0.5,-0.3),(0,0),(0.5,0.3) is linear.
  EXPECT_NEAR(q[tb], 1.5 * 0.6 * 0.2, 1e-14);
  const Eigen::MatrixXd C = coupler_jacobian(m, q);
  EXPECT_NEAR(C(tf, lf), -0.5, 1e-15);
  EXPECT_NEAR(C(tb, lb), 0.9, 1e-12);
  EXPECT_EQ(C(lf, lf), 1.0);
  EXPECT_EQ(C(tf, tf), 0.0);  // a dependent coordinate is not a variable of its own
  EXPECT_EQ(C(tf, lb), 0.0);
}

}  // namespace
}  // namespace trunkfes
