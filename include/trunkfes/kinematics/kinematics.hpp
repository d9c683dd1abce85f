// Forward kinematics over the joint tree, with the derivative of every body's
// pose with respect to every coordinate ("partial" Jacobians: each coordinate
// moved alone, couplers not applied). Free functions over (Model, workspace).
#pragma once
#include <vector>

#include <trunkfes/model/model.hpp>

namespace trunkfes {

using CoordinateJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Per-thread kinematic state and scratch.
struct KinematicsWorkspace {
  std::vector<double> q;                  // every coordinate (rad or m), couplers applied by the caller
  std::vector<Transform> body_in_ground;  // X_GB per body
  // One Jacobian store for every body (as Pinocchio's data.J), 6 x nq. Column k: d/dq_k of the
  // motion of everything coordinate k moves (its joint's child and that body's subtree, rigidly)
  // as a twist at the ground origin: rows 0-2 angular velocity w, rows 3-5 velocity v0 of the
  // point now at the ground origin. A point x on body b moves with v0 + w x x for the k in
  // model.body_coordinates[b]; the other coordinates do not move it.
  CoordinateJacobian coordinate_jacobian;
  bool has_jacobians = false;
};

KinematicsWorkspace make_kinematics_workspace(const Model& model);

// Entry check (as Pinocchio's model.check(data)): `data` was made for a model of this one's sizes
// (q of nq values, one pose per body, a 6 x nq Jacobian store) and the model has its tree structure
// (compute_tree_structure). Throws InputError naming `where`
// and both sizes; every stage that takes a KinematicsWorkspace calls it first.
void check_kinematics_workspace(const Model& model, const KinematicsWorkspace& data, const char* where);

// What compute_kinematics computes: body poses only, or poses and the partial Jacobians.
enum class KinematicsLevel { Poses, PosesAndJacobians };

// Fills body_in_ground (and coordinate_jacobian at PosesAndJacobians) from data.q.
void compute_kinematics(const Model& model, KinematicsWorkspace& data,
                        KinematicsLevel level = KinematicsLevel::PosesAndJacobians);

// d x / d q_k for a point x (in ground) fixed on `body`, for a coordinate k that moves the body
// (model.body_coordinates[body]; zero for the others, see coordinate_moves_body).
inline Vec3 point_jacobian_column(const KinematicsWorkspace& data, const Vec3& x, Eigen::Index k) {
  const auto col = data.coordinate_jacobian.col(k);
  return col.tail<3>() + col.head<3>().cross(x);
}

// Sets data.q to the model's defaults, then each (coordinate, value) pair,
// then applies the couplers.
void set_coordinates(const Model& model, KinematicsWorkspace& data, const std::vector<std::pair<int, double>>& values);

}  // namespace trunkfes
