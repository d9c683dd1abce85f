#include <trunkfes/statics/statics.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include <trunkfes/model/buffers.hpp>
#include <trunkfes/model/error.hpp>

namespace trunkfes {

Eigen::VectorXd gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin) {
  return gravity_generalized_force(model, kin, model.gravity);
}

Eigen::VectorXd gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin, const Vec3& gravity) {
  Eigen::VectorXd Q;
  gravity_generalized_force(model, kin, gravity, Q);
  return Q;
}

void gravity_generalized_force(const Model& model, const KinematicsWorkspace& kin, const Vec3& gravity, Eigen::VectorXd& Q) {
  Q.setZero(static_cast<Eigen::Index>(model.coordinates.size()));
  const CoordinateJacobian& J = kin.coordinate_jacobian;
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    if (body.mass == 0.0) continue;
    const Vec3 c = kin.body_in_ground[b].apply(body.mass_center);
    const Vec3 F = body.mass * gravity;
    // F . (v0 + w x c) = F . v0 + w . (c x F)
    const Vec3 M = c.cross(F);
    // Moment part first, then force part: the order fixes the sum's last bits.
    for (int k : model.body_coordinates[b]) Q[k] = Q[k] + J.col(k).head<3>().dot(M) + J.col(k).tail<3>().dot(F);
  }
}

void add_point_force_generalized_force(const Model& model, const KinematicsWorkspace& kin, int body, const Vec3& x, const Vec3& F,
                                       double sign, Eigen::VectorXd& Q) {
  check_kinematics_workspace(model, kin, "point_force_generalized_force");
  if (body < 0 || static_cast<std::size_t>(body) >= model.bodies.size() || !kin.has_jacobians)
    throw InputError("point_force_generalized_force: body " + std::to_string(body) + " outside the model's " +
                     std::to_string(model.bodies.size()) + " bodies, or no Jacobians computed");
  if (Q.size() != kin.coordinate_jacobian.cols())
    throw InputError("point_force_generalized_force: Q has " + std::to_string(Q.size()) + " values, the model " +
                     std::to_string(kin.coordinate_jacobian.cols()) + " coordinates");
  const CoordinateJacobian& J = kin.coordinate_jacobian;
  const Vec3 M = x.cross(F);
  for (int k : model.body_coordinates[static_cast<std::size_t>(body)])
    Q[k] += sign * (J.col(k).head<3>().dot(M) + J.col(k).tail<3>().dot(F));
}

Eigen::VectorXd point_force_generalized_force(const Model& model, const KinematicsWorkspace& kin, int body, const Vec3& x,
                                              const Vec3& F) {
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(kin.coordinate_jacobian.cols());
  add_point_force_generalized_force(model, kin, body, x, F, 1.0, Q);
  return Q;
}

MusculotendonState musculotendon_state(const Muscle& m, double lmt) {
  MusculotendonState s;
  s.musculotendon_length = lmt;
  const double l0 = m.optimal_fiber_length;
  const double width = l0 * std::sin(m.pennation_angle_at_optimal);  // constant thickness
  const double along = lmt - m.tendon_slack_length;                  // fibre projection on the tendon
  if (along > 0.0) {
    s.fiber_length = std::sqrt(width * width + along * along);
    s.pennation_angle = std::atan2(width, along);
  } else {
    // Shorter than the tendon: the fibre stands perpendicular, no force along the line.
    s.fiber_length = width;
    s.pennation_angle = std::numbers::pi / 2;
  }
  s.normalized_fiber_length = s.fiber_length / l0;
  s.active_force_length = m.active_force_length ? m.active_force_length->value(s.normalized_fiber_length) : 0.0;
  s.max_active_force = along > 0.0 ? m.max_isometric_force * s.active_force_length * (along / s.fiber_length) : 0.0;
  return s;
}

}  // namespace trunkfes

namespace trunkfes {

PoseWorkspace make_pose_workspace(const Model& model) {
  PoseWorkspace ws;
  ws.kin = make_kinematics_workspace(model);
  ws.geometry = make_muscle_geometry_workspace(model);
  ws.free = model.free_coordinates();
  ws.gravity = model.gravity;
  return ws;
}

std::vector<std::string> default_pose_muscle_warnings(const Model& model) {
  std::vector<std::string> out;
  if (model.muscles.empty()) return out;
  PoseWorkspace ws = make_pose_workspace(model);
  ws.kin.q = model.default_coordinates();
  apply_couplers(model, ws.kin.q);
  evaluate_pose(model, ws);
  for (std::size_t m = 0; m < model.muscles.size(); ++m) {
    const std::string name = "muscle '" + model.muscles[m].name + "': ";
    const double length = ws.geometry.length[m];
    if (length < 1e-3) {
      out.push_back(name + "path length " + std::to_string(length * 1000) + " mm at the default pose (near zero)");
      continue;
    }
    const auto row = ws.moment_arm_generalized.row(static_cast<Eigen::Index>(m));
    if (row.size() > 0 && row.cwiseAbs().maxCoeff() < 1e-6)
      out.push_back(name + "no moment arm about any free coordinate at the default pose (all below 1 micrometre)");
  }
  return out;
}

void evaluate_pose_joint_level(const Model& model, PoseWorkspace& ws) {
  compute_kinematics(model, ws.kin, KinematicsLevel::PosesAndJacobians);
  compute_muscle_geometry(model, ws.kin, ws.geometry, GeometryLevel::LengthsAndMomentArms);
  gravity_generalized_force(model, ws.kin, ws.gravity, ws.gravity_joint_level);
}

void evaluate_pose(const Model& model, PoseWorkspace& ws) {
  evaluate_pose_joint_level(model, ws);
  const auto nf = static_cast<Eigen::Index>(ws.free.size());
  if (model.couplers.empty()) {
    resize_buffer(ws.moment_arm_generalized, ws.geometry.moment_arm.rows(), nf);
    resize_buffer(ws.gravity_generalized, nf);
    for (Eigen::Index j = 0; j < nf; ++j) {
      ws.moment_arm_generalized.col(j) = ws.geometry.moment_arm.col(ws.free[j]);
      ws.gravity_generalized[j] = ws.gravity_joint_level[ws.free[j]];
    }
    return;
  }
  // Generalized = joint-level about the free coordinate plus, for each coupled
  // coordinate, its joint-level value times dq_dependent/dq_free (C is sparse).
  ws.coupler = coupler_jacobian(model, ws.kin.q);
  resize_buffer(ws.moment_arm_generalized, ws.geometry.moment_arm.rows(), nf);
  resize_buffer(ws.gravity_generalized, nf);
  for (Eigen::Index j = 0; j < nf; ++j) {
    const int f = ws.free[j];
    ws.moment_arm_generalized.col(j) = ws.geometry.moment_arm.col(f);
    ws.gravity_generalized[j] = ws.gravity_joint_level[f];
  }
  for (const CouplerConstraint& c : model.couplers)
    for (Eigen::Index j = 0; j < nf; ++j) {
      const double dq = ws.coupler(c.dependent, ws.free[j]);
      if (dq == 0.0) continue;
      ws.moment_arm_generalized.col(j) += dq * ws.geometry.moment_arm.col(c.dependent);
      ws.gravity_generalized[j] += dq * ws.gravity_joint_level[c.dependent];
    }
}

}  // namespace trunkfes
