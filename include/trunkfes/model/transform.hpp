// Rigid transforms and the rotation conventions OpenSim uses.
#pragma once
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace trunkfes {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Pose of frame B in frame A: x_A = R * x_B + p.
struct Transform {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  Vec3 apply(const Vec3& x) const { return R * x + p; }
  Transform operator*(const Transform& o) const { return {R * o.R, R * o.p + p}; }
  Transform inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

// Rotation by `angle` (rad) about a unit axis (Rodrigues).
inline Mat3 rotation_about_axis(const Vec3& unit_axis, double angle) {
  return Eigen::AngleAxisd(angle, unit_axis).toRotationMatrix();
}

// OpenSim's "orientation" / "xyz_body_rotation": body-fixed X-Y-Z sequence,
// R = Rx(a) * Ry(b) * Rz(c).
inline Mat3 rotation_body_fixed_xyz(const Vec3& angles) {
  return rotation_about_axis(Vec3::UnitX(), angles.x()) * rotation_about_axis(Vec3::UnitY(), angles.y()) *
         rotation_about_axis(Vec3::UnitZ(), angles.z());
}

// The angles (a, b, c) with R = Rx(a) Ry(b) Rz(c): the inverse of rotation_body_fixed_xyz (at
// gimbal lock, |b| = 90 deg, all of the remaining rotation goes in a).
inline Vec3 body_fixed_xyz_angles(const Mat3& R) {
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  if (std::abs(R(0, 2)) < 1.0 - 1e-12) return {std::atan2(-R(1, 2), R(2, 2)), b, std::atan2(-R(0, 1), R(0, 0))};
  return {std::atan2(R(2, 1), R(1, 1)), b, 0.0};
}

}  // namespace trunkfes
