// OpenSim's MuscleAnalysis over a set of poses, for any front-end (`trunkfes muscle-analysis` is
// one): every coordinate at its default, some held at given values, one optionally swept; each
// pose evaluated (kinematics, paths, lengths, moment arms, gravity) and handed to the caller, and
// where a muscle's wraps switch on or off between consecutive poses.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <trunkfes/model/model.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/statics/statics.hpp>

namespace trunkfes {

// The coordinate a caller may set by name: one the model has that no coupler drives. Throws
// InputError naming it (and, for a coupled one, the coordinate to set instead).
int settable_coordinate(const Model& model, const std::string& name);

// Whether a coordinate is an angle (rotational or coupled) rather than a length (translational).
bool is_angle(const Coordinate& c);

// A value the caller gave for `c` (an angle in `unit`, a translation in metres) in trunkfes'
// units (rad or m).
double coordinate_value(const Coordinate& c, double given, AngleUnit unit);

// from, from + step, ..., up to `to` (1e-9 of a step of slack), in the caller's units. Throws
// InputError when the step is not positive, `to` is below `from` or there would be more than
// 10^6 values.
std::vector<double> sweep_values(double from, double to, double step);

// The moment arm (m) OpenSim's Muscle::computeMomentArm reports about a coupled coordinate: the
// independent (free) coordinate's moment arm divided by the coupler's slope
// d q_dependent / d q_independent at the pose (as measured in OpenSim 4; it is neither the
// joint-level moment arm nor the free one). `ws` evaluated by evaluate_pose. NaN for a
// coordinate no coupler drives from a free coordinate, or where the slope is 0.
double opensim_coupled_moment_arm(const Model& model, const PoseWorkspace& ws, int muscle, int coordinate);

// The coordinates opensim_coupled_moment_arm answers for: coupled to a free coordinate, in
// model order.
std::vector<int> coupled_coordinates(const Model& model);

// One muscle's wrap switching on or off between two consecutive poses.
struct WrapEvent {
  int muscle = 0;  // index into model.muscles
  int wrap = 0;    // index into that muscle's wraps
  bool on = false;
  std::size_t before_pose = 0, after_pose = 0;
};

// Evaluates poses 0 .. n-1 in order: the `held` coordinates (index, rad or m) at their values and,
// when `swept_values` is not empty, coordinate `swept` at swept_values[p] (n = its size; else one
// pose); calls visit(p, ws) after each pose with `ws` evaluated (evaluate_pose). Returns the wrap
// events by pose, then muscle, then wrap. `ws` must be made for `model`.
std::vector<WrapEvent> run_muscle_analysis(const Model& model, const std::vector<std::pair<int, double>>& held, int swept,
                                           const std::vector<double>& swept_values, PoseWorkspace& ws,
                                           const std::function<void(std::size_t, const PoseWorkspace&)>& visit);

}  // namespace trunkfes
