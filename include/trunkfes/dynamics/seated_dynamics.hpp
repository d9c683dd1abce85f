// Forward dynamics of the seated model's free DOFs, on Simbody (Debian's
// libsimbody-dev, the engine under OpenSim; docs/simulation.md says why): the bodies the
// equilibrium DOFs move, each joint a Simbody FunctionBased mobilizer built from the model's own
// transform axes (as OpenSim builds a CustomJoint), the model's couplers as Simbody coordinate
// couplers, every other coordinate held where the seated configuration puts it. The applied
// forces come from this project's engine at the current coordinates: gravity (the seat's), the
// passive joint moments of the reference study's model, viscous damping at the DOFs, and the case's muscles
// (the static muscle model, F = a Fmax_stim fL cos(alpha), with first-order activation dynamics).
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include <trunkfes/study/seated_statics.hpp>

namespace trunkfes {

// How the coupled lumbar levels carry load in motion.
enum class CoupledLevels {
  // the reference study's assumption, as the statics makes it: the static loads (gravity, muscles, external
  // forces) at the coupled levels are carried by passive tissue there, so only each DOF's own
  // joint-level loads drive it and a posture the study holds is an equilibrium. The tissue does
  // work as the spine moves: energy is not conserved.
  Tissue,
  // Workless couplers: every level's load acts through the coupling (a conservative system; its
  // equilibria are those of the couplers-applied moments, not the study's).
  Rigid,
};

// How the motion is integrated.
enum class Integrator {
  // The default, for speed: the DOF angles themselves are the state (the couplers, which must be
  // linear, give every moving coordinate from them), each step a classical Runge-Kutta (4th order)
  // step on C'MC x'' = C'(f - c): Simbody's mass matrix M and Coriolis forces c on the tree
  // without constraints, the engine's forces f, C the couplers' constant Jacobian.
  FixedStep,
  // The reference: Simbody's own Runge-Kutta-Merson integrator, error controlled (`accuracy`), on
  // the full tree with the couplers as constraints. Slower; the tests check FixedStep against it.
  ErrorControlled,
};

struct DynamicsSettings {
  Integrator integrator = Integrator::FixedStep;
  // FixedStep's longest step (s): advance() splits its interval into the fewest equal steps no
  // longer than this.
  double step = 0.005;
  CoupledLevels coupled_levels = CoupledLevels::Tissue;
  double dof_damping = 0.0;  // N m s / rad, viscous, on every equilibrium DOF
  // First-order activation dynamics, da/dt = (u - a) / tau: tau is the activation time when the
  // excitation u exceeds the activation a, else the deactivation time (s; Thelen 2003's defaults).
  double activation_time = 0.015, deactivation_time = 0.060;
  bool muscles = true;     // false: no muscle force at all (gravity, passive moments, damping)
  double accuracy = 1e-6;  // ErrorControlled's relative accuracy
};

// What acts on the user during a step, constant through it.
struct DynamicsInput {
  Eigen::VectorXd excitation;             // per channel of the case, [0, 1] (empty: all 0)
  Vec3 seat_acceleration = Vec3::Zero();  // m/s^2 (ground frame): the wheelchair's; -m a on every body
  // N (ground frame): a push at the shoulders, shared equally by the origins of the bodies that
  // carry the study's hand load points (the arms: their origins are the shoulder joints' centres).
  Vec3 shoulder_force = Vec3::Zero();
};

// One case's seated user in motion. Not copyable (Simbody's system); one per thread.
class SeatedDynamics {
 public:
  // InputError naming the DOF when an equilibrium DOF is not one free coordinate, or the seat
  // body moves with the DOFs; with FixedStep, naming the coupler that is not linear. advance()
  // throws InputError for a shoulder push when the study names no hand load points.
  SeatedDynamics(const Model& model, const SeatedSetup& setup, const Case& c, const DynamicsSettings& settings);
  ~SeatedDynamics();
  SeatedDynamics(const SeatedDynamics&) = delete;
  SeatedDynamics& operator=(const SeatedDynamics&) = delete;

  // At rest at a study posture (rad), time 0, each channel's activation as given (empty: 0).
  void start_at_posture(double trunk_pitch, double trunk_roll, const Eigen::VectorXd& activation = {});
  // From explicit DOF angles (rad, per equilibrium DOF: direction.of(q)) and velocities (rad/s).
  void start_at(const Eigen::VectorXd& dof_angle, const Eigen::VectorXd& dof_velocity, const Eigen::VectorXd& activation = {});
  // Integrates `seconds` under `input` (its excitations drive the activations from where they are).
  void advance(double seconds, const DynamicsInput& input);

  double time() const;                             // s
  Eigen::VectorXd dof_angle() const;               // per equilibrium DOF, rad
  Eigen::VectorXd dof_velocity() const;            // rad/s
  Eigen::VectorXd activation() const;              // per channel, now
  const std::vector<double>& coordinates() const;  // every model coordinate now (rad or m)
  double kinetic_energy() const;                   // J
  // Gravity's and the passive springs' potential energy (J, from an arbitrary reference): with
  // Rigid levels, no muscles and no damping, kinetic plus this is conserved.
  double potential_energy() const;
  // The mass matrix of the DOFs with the couplers applied (dofs x dofs, kg m^2), at the current
  // coordinates: C' M C for the moving coordinates' M and the couplers' Jacobian C.
  Eigen::MatrixXd dof_mass_matrix() const;
  // The generalized force each DOF feels (N m) at given DOF angles, at rest, the activations held:
  // what drives the motion (for the linearised stiffness, -d/dq of it). Does not change the state.
  Eigen::VectorXd dof_force_at(const Eigen::VectorXd& dof_angle) const;
  // Per unit activation of each channel, the generalized force its muscles put on each DOF at
  // these DOF angles (dofs x channels, N m): the muscle part of dof_force_at, for the feedback's
  // allocation. Does not change the state.
  Eigen::MatrixXd channel_dof_forces(const Eigen::VectorXd& dof_angle) const;
  // Each case muscle's force now (N, along its path; the muscles in Case::channels order).
  Eigen::VectorXd muscle_force() const;
  // Every model coordinate at these DOF angles (the couplers applied, the held ones where the
  // seated configuration puts them), and the DOF angles of a coordinate vector.
  void coordinates_at(const Eigen::VectorXd& dof_angle, std::vector<double>& q) const;
  Eigen::VectorXd dof_angles_of(const std::vector<double>& q) const;
  // Simbody's pose of every body the DOFs move, in ground, per model body (the identity for the
  // bodies fixed to the seat, which Simbody does not carry).
  std::vector<Transform> body_poses() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trunkfes
