// Muscle paths: active path points, wrapping, musculotendon length and moment
// arms r = -dl/dq. Moment arms are analytic: each path segment's unit vector
// projected on the motion of its end points, wrap contact points moving with
// the wrap body, which is exact because every wrapped path is a shortest path
// (the envelope theorem).
#pragma once
#include <span>
#include <vector>

#include <trunkfes/geometry/wrapping.hpp>
#include <trunkfes/kinematics/kinematics.hpp>

namespace trunkfes {

// One vertex of the current path: a path point or a wrap contact point.
struct PathNode {
  Vec3 position = Vec3::Zero();  // ground
  int body = -1;
  int point = -1;            // index into Muscle::points, or -1 for a wrap contact point
  int wrap = -1;             // index into Muscle::wraps for contact points
  bool wrap_start = false;   // first contact point of a wrap: the surface arc follows
  double arc_to_next = 0.0;  // surface length to the next node (set on the first contact point)
};

// A force applied at point x (ground) fixed on a body; used to map a unit
// path tension to generalized forces.
struct PointForce {
  int body = -1;
  Vec3 x = Vec3::Zero(), f = Vec3::Zero();
};

struct MusclePath {
  double length = 0.0;
  std::vector<PathNode> nodes;
  std::vector<unsigned char> wrap_active;  // per PathWrap of the muscle
  // Why each wrap is on or off, for reporting switches: the status of the
  // chosen segment (or of the last segment tried), and whether a finite
  // cylinder's ends cut it off. Switches that are not tangential (and so make
  // the length jump) come only from Wrapped (quadrant) or cut-off states.
  std::vector<WrapStatus> wrap_status;
  std::vector<unsigned char> wrap_cut_by_ends;
  std::vector<signed char> wrap_direction;  // cylinders: side gone round
  // Scratch of the wrap passes (the order the wraps are tried in, each one's status in the pass),
  // kept with the path so that a pose evaluation allocates nothing once the buffers are sized.
  std::vector<int> wrap_order;
  std::vector<WrapStatus> wrap_pass_status;
};

// Scratch and results for all muscles, one per thread.
struct MuscleGeometryWorkspace {
  std::vector<double> length;     // per muscle
  Eigen::MatrixXd moment_arm;     // muscles x coordinates, joint-level (each coordinate moved alone)
  std::vector<MusclePath> paths;  // per muscle
  std::vector<PointForce> forces;
  std::vector<Vec3> node_forces;
  std::vector<double> length_gradient;  // scratch: dl/dq of one muscle, per coordinate (m/rad or m/m)
};

MuscleGeometryWorkspace make_muscle_geometry_workspace(const Model& model);

// Path of one muscle (index 0 to muscles - 1) at the pose in `kin` (kinematics must be current).
// Throws InputError for an index outside the model or data made for another model.
void compute_path(const Model& model, const KinematicsWorkspace& kin, int muscle, MusclePath& path);

// What compute_muscle_geometry computes: lengths only, or lengths and joint-level moment arms.
enum class GeometryLevel { Lengths, LengthsAndMomentArms };

// Lengths of all muscles and, at LengthsAndMomentArms, joint-level moment arms
// about every coordinate (kin must then hold Jacobians). Generalized moment
// arms about free coordinates are coupler_jacobian(model, q)^T applied to a row. `kin` and `data`
// must be made for `model` (InputError otherwise).
void compute_muscle_geometry(const Model& model, const KinematicsWorkspace& kin, MuscleGeometryWorkspace& data,
                             GeometryLevel level = GeometryLevel::LengthsAndMomentArms);
// The same for the listed muscles only (indices 0 to muscles - 1; InputError otherwise): their
// lengths and moment-arm rows are set, the other muscles' are left as they were. For the
// simulation, which needs only a case's muscles at every force evaluation.
void compute_muscle_geometry(const Model& model, const KinematicsWorkspace& kin, std::span<const int> muscles,
                             MuscleGeometryWorkspace& data, GeometryLevel level = GeometryLevel::LengthsAndMomentArms);

}  // namespace trunkfes
