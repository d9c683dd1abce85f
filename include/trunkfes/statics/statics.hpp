// Statics over the kinematic state: generalized gravity forces, the
// generalized force of a point load, and the musculotendon state (rigid
// tendon at slack length, constant-thickness pennation, maximum active force).
#pragma once
#include <trunkfes/geometry/muscle_geometry.hpp>
#include <trunkfes/kinematics/kinematics.hpp>

namespace trunkfes {

// Generalized gravity force on every coordinate, joint-level (each coordinate
// moved alone, couplers not applied): Q_k = sum_b m_b g . d c_b / d q_k.
// Positive Q_k: gravity pushes q_k up. For a joint coordinate this is the
// moment of gravity of all bodies distal to the joint about that axis.
// Generalized (couplers applied): coupler_jacobian(model, q)^T * Q.
Eigen::VectorXd gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin);
// The same for gravity of another direction (a seat tilted in ground).
Eigen::VectorXd gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin, const Vec3& gravity);
// The same into Q (resized to nq; no allocation when it already has that size).
void gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin, const Vec3& gravity, Eigen::VectorXd& Q);

// Same for a force F (ground, N) applied at point x (ground) fixed on `body`.
Eigen::VectorXd point_force_generalized_force(const Model& model, const KinematicsWorkspace& kin, int body, const Vec3& x_ground,
                                              const Vec3& force_ground);
// Q += sign x that generalized force (Q of nq values; sign +1 or -1), with no allocation.
void add_point_force_generalized_force(const Model& model, const KinematicsWorkspace& kin, int body, const Vec3& x_ground,
                                       const Vec3& force_ground, double sign, Eigen::VectorXd& Q);

struct MusculotendonState {
  double musculotendon_length = 0.0;  // m
  double fiber_length = 0.0;          // m
  double normalized_fiber_length = 0.0;
  double pennation_angle = 0.0;      // rad
  double active_force_length = 0.0;  // fL(l~)
  double max_active_force = 0.0;     // Fmax fL cos(alpha): the force at full activation, along the tendon
};

// Rigid tendon at slack length; fibre of constant thickness l0 sin(alpha0).
MusculotendonState musculotendon_state(const Muscle& muscle, double musculotendon_length);

}  // namespace trunkfes

namespace trunkfes {

// Everything one pose needs, per thread: kinematics, muscle geometry,
// generalized (couplers applied) moment arms about the free coordinates and
// gravity forces. Set ws.kin.q (with couplers applied), then evaluate_pose.
struct PoseWorkspace {
  KinematicsWorkspace kin;
  MuscleGeometryWorkspace geometry;
  std::vector<int> free;                    // free coordinate indices (columns below)
  Eigen::MatrixXd coupler;                  // dq/dq, nq x nq
  Eigen::MatrixXd moment_arm_generalized;   // muscles x free coordinates
  Eigen::VectorXd gravity_joint_level;      // per coordinate, each moved alone
  Eigen::VectorXd gravity_generalized;      // per free coordinate
  Vec3 gravity = Vec3(0.0, -9.80665, 0.0);  // the gravity those use (m/s^2, ground): the model's, or a seat's
};

// Muscles that do nothing at the model's default pose (the load-time checks of
// degenerate_muscle_warnings see only the file): a path shorter than 1 mm, or a moment arm below
// 1 micrometre about every free coordinate. Each named with what was found.
std::vector<std::string> default_pose_muscle_warnings(const Model& model);

PoseWorkspace make_pose_workspace(const Model& model);  // gravity = the model's
void evaluate_pose(const Model& model, PoseWorkspace& ws);
// The joint-level part only (kinematics, lengths, joint-level moment arms, gravity_joint_level): what
// seated statics uses; moment_arm_generalized and gravity_generalized are left as they were.
void evaluate_pose_joint_level(const Model& model, PoseWorkspace& ws);

}  // namespace trunkfes
