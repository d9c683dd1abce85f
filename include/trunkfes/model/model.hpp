// The immutable musculoskeletal model: bodies, joints, coordinates, coupler
// constraints, wrap objects and muscles. Built by a model-file reader (or in
// code), then only read: per-thread scratch lives in the workspaces (KinematicsWorkspace,
// MuscleGeometryWorkspace, PoseWorkspace, SeatedWorkspace), made for one model and checked against it.
// Units: metres, kilograms, newtons, radians (degrees only at the edges).
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/functions.hpp>
#include <trunkfes/model/muscle_curves.hpp>
#include <trunkfes/model/transform.hpp>
#include <trunkfes/model/units.hpp>

namespace trunkfes {

struct Body {
  std::string name;
  double mass = 0.0;
  Vec3 mass_center = Vec3::Zero();  // in the body frame
  std::array<double, 6> inertia{};  // Ixx Iyy Izz Ixy Ixz Iyz about the mass centre
  int parent_joint = -1;            // joint whose child this body is (-1 for ground)
};

enum class MotionType { Rotational, Translational, Coupled };

struct Coordinate {
  std::string name;
  int joint = -1;
  MotionType motion_type = MotionType::Rotational;
  double default_value = 0.0;  // rad or m
  double range_min = -1e300, range_max = 1e300;
  bool clamped = false;
  bool locked = false;
  bool prescribed = false;
  int coupler = -1;  // coupler constraint that makes this coordinate dependent, or -1
  bool is_free() const { return !locked && !prescribed && coupler < 0; }
};

// One of the six spatial-transform axes of a joint: a displacement
// f(q_coordinate) along/about `axis` (unit, in the joint's parent frame F for
// translations; body-fixed successive frames for rotations).
struct TransformAxis {
  Vec3 axis = Vec3::UnitX();
  FunctionPtr function;  // null: axis unused (zero displacement)
  int coordinate = -1;   // -1: function of nothing (a constant)
};

struct Joint {
  std::string name;
  std::string type;  // OpenSim element name (CustomJoint, PinJoint, ...)
  int parent_body = -1, child_body = -1;
  Transform parent_offset;  // frame F in the parent body
  Transform child_offset;   // frame M in the child body
  std::array<TransformAxis, 3> rotation;
  std::array<TransformAxis, 3> translation;
  std::vector<int> coordinates;  // in the joint's own order
};

// q_dependent = scale_factor * f(q_independent)  (OpenSim CoordinateCouplerConstraint)
struct CouplerConstraint {
  std::string name;
  int dependent = -1;
  int independent = -1;
  FunctionPtr function;
  double scale_factor = 1.0;
};

enum class WrapShape { Cylinder, Sphere, Ellipsoid };

struct WrapObject {
  std::string name;
  WrapShape shape = WrapShape::Cylinder;
  int body = -1;
  Transform pose;                  // wrap frame in the body frame
  double radius = 0.0;             // cylinder, sphere
  double length = 0.0;             // cylinder (axis z, centred)
  Vec3 dimensions = Vec3::Zero();  // ellipsoid semi-axes
  int quadrant_axis = -1;          // 0,1,2 for x,y,z; -1 = "all"
  int quadrant_sign = 0;           // +1/-1, 0 = unconstrained
  bool active = true;
};

enum class PathPointKind { Fixed, Conditional, Moving };

struct PathPoint {
  std::string name;
  PathPointKind kind = PathPointKind::Fixed;
  int body = -1;
  Transform frame;               // point's parent frame in the body (offset frames resolved)
  Vec3 location = Vec3::Zero();  // in `frame`
  // Conditional: active iff range_min <= q[coordinate] <= range_max.
  int coordinate = -1;
  double range_min = 0.0, range_max = 0.0;
  // Moving: location[i] = functions[i](q[coordinates[i]]) (null: fixed location[i]).
  std::array<FunctionPtr, 3> functions;
  std::array<int, 3> coordinates{-1, -1, -1};
};

struct PathWrap {
  int wrap_object = -1;
  int range_begin = -1, range_end = -1;  // 1-based path-point indices, -1 = path end
};

struct Muscle {
  std::string name;
  std::string type;  // OpenSim class (Thelen2003Muscle, ...)
  bool applies_force = true;
  double max_isometric_force = 0.0;         // N
  double optimal_fiber_length = 0.0;        // m
  double tendon_slack_length = 0.0;         // m
  double pennation_angle_at_optimal = 0.0;  // rad
  ActiveForceLengthCurvePtr active_force_length;
  std::vector<PathPoint> points;
  std::vector<PathWrap> wraps;
};

// A named frame fixed on a body (OpenSim PhysicalOffsetFrame), e.g. a load point.
struct Frame {
  std::string path;  // e.g. /bodyset/arm_r/hand_load_point
  int body = -1;
  Transform pose;  // in the body
};

struct Model {
  std::string name;
  std::string source_file;
  Vec3 gravity{0.0, -9.80665, 0.0};
  std::vector<Body> bodies;   // [0] is ground
  std::vector<Joint> joints;  // topological order: a joint's parent body is placed before its child
  std::vector<Coordinate> coordinates;
  std::vector<CouplerConstraint> couplers;  // in evaluation order
  std::vector<WrapObject> wrap_objects;
  std::vector<Muscle> muscles;
  std::vector<Frame> frames;          // offset frames attached to bodies (not the joints' own frames)
  std::vector<std::string> warnings;  // from reading the file
  // The tree structure, computed once (compute_tree_structure; the reader does it): per body, the
  // coordinates of the joints between it and ground, ascending (Pinocchio's "supports"): the
  // coordinates that can move it, and the only non-zero columns of its Jacobian.
  std::vector<std::vector<int>> body_coordinates;

  int find_body(const std::string& n) const;
  int find_coordinate(const std::string& n) const;
  int find_joint(const std::string& n) const;
  int find_muscle(const std::string& n) const;
  // By full path, or by the last path element when that is unique; -1 if none.
  int find_frame(const std::string& path_or_name) const;
  double total_mass() const;
  std::vector<double> default_coordinates() const;  // couplers applied
  std::vector<int> free_coordinates() const;
};

// The coordinate that moves coordinate k: its coupler's independent coordinate
// if a coupler drives it, else k itself.
inline int driving_coordinate(const Model& model, int k) {
  const int cp = model.coordinates[static_cast<std::size_t>(k)].coupler;
  return cp >= 0 ? model.couplers[static_cast<std::size_t>(cp)].independent : k;
}

// Coordinates the couplers drive are overwritten from their independent ones.
void apply_couplers(const Model& model, std::vector<double>& q);

// dq/dq_free: nq x nq matrix, identity on free/locked coordinates, coupler
// derivatives on dependent ones. Generalized quantities = C^T * joint-level ones.
Eigen::MatrixXd coupler_jacobian(const Model& model, const std::vector<double>& q);

// Checks the model's internal consistency (indices, tree order, positive
// muscle parameters); throws InputError naming the element.
void validate(const Model& model);

// Validates the model (validate) and fills model.body_coordinates from its joints. The .osim reader
// calls it; a model built or changed by hand (its bodies, joints or coordinates) calls it before
// kinematics, which refuse a model without it.
void compute_tree_structure(Model& model);

// Whether OpenSim reads coordinate k's column of a motion file (.sto/.mot) with inDegrees=yes as
// degrees, and writes it so: only coordinates whose OpenSim motion type is Rotational are
// converted (SimbodyEngine's convertDegreesToRadians scales the Rotational columns alone). A
// CustomJoint coordinate is Rotational when one of its joint's rotation axes is driven by it through
// a LinearFunction of slope exactly 1 and it is among the joint's first three coordinates; else
// Translational (that axis but a later coordinate) or Coupled (CustomJoint::constructCoordinates).
// The other joint types drive their angles so (the reader gives them identity functions). A knee
// whose rotation follows a spline of its coordinate is Coupled there: its column stays in radians.
bool opensim_reads_as_degrees(const Model& model, int k);

// Whether coordinate k can move body b (k is in model.body_coordinates[b]).
bool coordinate_moves_body(const Model& model, int k, int b);

// Muscles a designer should not trust, each named with what is wrong:
// consecutive path points that coincide on one body, a path whose points
// and wraps all ride on one body (its length never changes: no moment arm about
// any coordinate), optimal fibre length outside 2 mm-1 m, tendon slack length
// outside 0-1 m, maximum isometric force not positive. The reader adds these to
// Model::warnings. A study refuses a case that stimulates such a muscle.
std::vector<std::string> degenerate_muscle_warnings(const Model& model);
// What is wrong with one muscle, as above (empty: nothing found).
std::vector<std::string> muscle_degeneracies(const Model& model, const Muscle& muscle);

}  // namespace trunkfes
