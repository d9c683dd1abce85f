#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/model/error.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trunkfes {

KinematicsWorkspace make_kinematics_workspace(const Model& model) {
  KinematicsWorkspace d;
  d.q = model.default_coordinates();
  d.body_in_ground.assign(model.bodies.size(), Transform{});
  d.coordinate_jacobian = CoordinateJacobian::Zero(6, static_cast<Eigen::Index>(model.coordinates.size()));
  return d;
}

void check_kinematics_workspace(const Model& model, const KinematicsWorkspace& data, const char* where) {
  const std::size_t nq = model.coordinates.size(), nb = model.bodies.size();
  if (model.body_coordinates.size() != nb)
    throw InputError(std::string(where) + ": model '" + model.name +
                     "' has no tree structure (call compute_tree_structure after building or changing its joints)");
  if (data.q.size() == nq && data.body_in_ground.size() == nb && data.coordinate_jacobian.cols() == static_cast<Eigen::Index>(nq))
    return;
  throw InputError(std::string(where) + ": the kinematics workspace was not made for this model (model '" + model.name +
                   "': " + std::to_string(nq) + " coordinates, " + std::to_string(nb) + " bodies; workspace: q of " +
                   std::to_string(data.q.size()) + " values, " + std::to_string(data.body_in_ground.size()) + " bodies)");
}

void set_coordinates(const Model& model, KinematicsWorkspace& data, const std::vector<std::pair<int, double>>& values) {
  data.q.resize(model.coordinates.size());
  for (std::size_t i = 0; i < data.q.size(); ++i) data.q[i] = model.coordinates[i].default_value;
  for (const auto& [c, v] : values) {
    if (c < 0 || static_cast<std::size_t>(c) >= data.q.size())
      throw InputError("set_coordinates: coordinate index " + std::to_string(c) + " outside 0-" +
                       std::to_string(data.q.size() - 1) + " (model '" + model.name + "')");
    data.q[static_cast<std::size_t>(c)] = v;
  }
  apply_couplers(model, data.q);
}

void compute_kinematics(const Model& model, KinematicsWorkspace& data, KinematicsLevel level) {
  const bool with_jacobians = level == KinematicsLevel::PosesAndJacobians;
  check_kinematics_workspace(model, data, "compute_kinematics");
  data.body_in_ground[0] = Transform{};
  for (const Joint& j : model.joints) {
    const Transform& X_GP = data.body_in_ground[j.parent_body];
    const Transform X_GF = X_GP * j.parent_offset;

    // Rotations are body-fixed and successive: R_FM = R1 R2 R3 (Simbody's
    // FunctionBased mobilizer, which OpenSim's CustomJoint builds on).
    Mat3 R_FM = Mat3::Identity();
    CoordinateJacobian* J = nullptr;
    if (with_jacobians) {
      // The joint's own coordinates' columns (no other joint uses them: validate): the twist they
      // give its child, and with it the child's whole subtree.
      J = &data.coordinate_jacobian;
      for (const auto* axes : {&j.rotation, &j.translation})
        for (const TransformAxis& a : *axes)
          if (a.function && a.coordinate >= 0) J->col(a.coordinate).setZero();
    }
    Vec3 w_cols[3];
    for (int i = 0; i < 3; ++i) {
      const TransformAxis& a = j.rotation[i];
      if (!a.function) continue;
      const double x = a.coordinate >= 0 ? data.q[a.coordinate] : 0.0;
      const double angle = a.function->value(x);
      if (J && a.coordinate >= 0) w_cols[i] = X_GF.R * (R_FM * a.axis) * a.function->derivative(x);
      R_FM = R_FM * rotation_about_axis(a.axis, angle);
    }
    Vec3 p_FM = Vec3::Zero();
    for (const TransformAxis& a : j.translation) {
      if (!a.function) continue;
      const double x = a.coordinate >= 0 ? data.q[a.coordinate] : 0.0;
      p_FM += a.axis * a.function->value(x);
    }
    const Transform X_GM{X_GF.R * R_FM, X_GF.apply(p_FM)};
    data.body_in_ground[j.child_body] = X_GM * j.child_offset.inverse();

    if (J) {
      // Twist of the joint per coordinate, moved to the ground origin.
      const Vec3& o_M = X_GM.p;
      for (int i = 0; i < 3; ++i) {
        const TransformAxis& a = j.rotation[i];
        if (!a.function || a.coordinate < 0) continue;
        J->col(a.coordinate).head<3>() += w_cols[i];
        J->col(a.coordinate).tail<3>() -= w_cols[i].cross(o_M);
      }
      for (const TransformAxis& a : j.translation) {
        if (!a.function || a.coordinate < 0) continue;
        const double x = data.q[a.coordinate];
        J->col(a.coordinate).tail<3>() += X_GF.R * a.axis * a.function->derivative(x);
      }
    }
  }
  data.has_jacobians = with_jacobians;
}

}  // namespace trunkfes
