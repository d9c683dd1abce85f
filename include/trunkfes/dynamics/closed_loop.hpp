// The seated user under the posture controller: a case's exported table as
// feedforward from the desired posture, plus PD feedback on the measured trunk pitch and roll,
// the excitations saturated to [0, 1]; a scenario of a desired-posture trajectory and
// disturbances (a braking wheelchair's seat acceleration, a push at the shoulders); and the
// verdict, held or fell. Angles in radians inside, times in seconds. The scenario and the
// controller's settings are the user's (scenario.hpp, SimulationSettings below).
#pragma once
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/scenario.hpp>
#include <trunkfes/dynamics/seated_dynamics.hpp>

namespace trunkfes {

// The feedback law, on the posture as a pelvis and a thorax sensor measure it: each equilibrium
// DOF's error e from the desired posture's DOF angles (the study's posture mapping, its
// pelvic-lumbar split and no twist) asks for the acceleration of a damped oscillator back to it,
// w^2 e + 2 zeta w e' (w = 2 pi f), with the pitch loop's f and zeta on the DOFs trunk pitch moves
// (pelvic and lumbar pitch) and the roll loop's on those roll moves (twist is left to its passive
// stiffness); the DOFs' mass matrix makes it a corrective generalized force (a PD whose gains
// scale with the inertia each DOF moves: the lumbosacral angle carries the whole coupled lumbar
// chain), and the channels make that force from the table's excitations (allocate_feedback in
// closed_loop.cpp). Feedback on trunk pitch alone cannot hold the trunk: the pelvis and lumbar
// spine then fold against each other unseen (the fastest open-loop mode). The defaults come from
// a scan of case 8 (docs/simulation.md).
struct FeedbackGains {
  double pitch_frequency_hz = 2.0, pitch_damping_ratio = 1.0;
  double roll_frequency_hz = 2.0, roll_damping_ratio = 1.0;
};

struct ClosedLoopSettings {
  double controller_period = 0.02;  // s: the controller's update interval (50 Hz)
  FeedbackGains gains;
  bool feedback = true;  // false: the table's feedforward alone (open loop)
  // Fell: the trunk's pitch or roll more than this from the desired posture (rad).
  double fall_limit = 0.5235987755982988;  // 30 deg
};

// [simulation]: the closed loop's controller and the dynamics' settings the study file gives.
struct SimulationSettings {
  ClosedLoopSettings closed_loop;
  double dof_damping = 0.0;                                   // N m s / rad
  double activation_time = 0.015, deactivation_time = 0.060;  // s
  // How the coupled lumbar levels carry load in motion (CoupledLevels, seated_dynamics.hpp):
  // false, "tissue" (the statics' assumption); true, "rigid" (workless couplers).
  bool rigid_coupled_levels = false;
};

// The dynamics a study's [simulation] asks for (its damping, activation times and coupled levels;
// the rest DynamicsSettings' defaults).
DynamicsSettings dynamics_settings(const SimulationSettings& simulation);

// One controller period's record (its start).
struct SimulationFrame {
  double time = 0.0;
  double pitch = 0.0, roll = 0.0, desired_pitch = 0.0, desired_roll = 0.0;  // rad
  std::vector<double> coordinates;                                          // every model coordinate (rad or m)
  Eigen::VectorXd excitation;    // per channel, what the controller commanded for the period
  Eigen::VectorXd activation;    // per channel, at the frame's time
  Eigen::VectorXd muscle_force;  // per case muscle (Case::channels order), N, at the frame's time
  bool outside_region = false;   // the table's lookup fell outside its region (nearest node used)
  Vec3 seat_acceleration = Vec3::Zero(), shoulder_push = Vec3::Zero();  // the scenario's (forward, up, right)
};

struct SimulationResult {
  std::vector<SimulationFrame> frames;  // one per controller period, and the end
  bool fell = false;
  double fell_at = 0.0;                                // s, when fell
  double max_pitch_error = 0.0, max_roll_error = 0.0;  // rad, |desired - measured|
  double rms_pitch_error = 0.0, rms_roll_error = 0.0;
  // Frames whose desired posture lay outside the table's region (the nearest region node's
  // excitations were used there), and the time of the first (NaN when none).
  long frames_outside_region = 0;
  double first_outside_region_at = std::numeric_limits<double>::quiet_NaN();
};

// Runs the scenario: the case's dynamics started at rest at the first desired posture with the
// table's excitations as activations; every controller period, the table at the desired posture
// plus the feedback, saturated; stops early when the user falls. InputError for a scenario
// without waypoints or with a non-positive duration, or a table of another case.
// `progress(done, total)` is called with the controller periods run.
SimulationResult simulate_closed_loop(const Model& model, const SeatedSetup& setup, const ControllerTable& table,
                                      const Scenario& scenario, const ClosedLoopSettings& settings,
                                      const DynamicsSettings& dynamics, const std::function<void(long, long)>& progress = {});

// A run's size before it starts: its controller periods (frames: one each, and the end) and the
// bytes its frames hold and its files (motion, excitations, activations, forces) take, per
// coordinate, channel and muscle of the case.
struct SimulationSize {
  long periods = 0;
  double memory_bytes = 0, disk_bytes = 0;
};
SimulationSize simulation_size(const Model& model, const Case& c, const Scenario& scenario, const ClosedLoopSettings& settings);
// Wall seconds one controller period takes: the case's dynamics at rest at the nominal posture,
// advanced a few periods with its channels off, timed.
double measure_seconds_per_period(const Model& model, const SeatedSetup& setup, const Case& c, const ClosedLoopSettings& settings,
                                  const DynamicsSettings& dynamics);

}  // namespace trunkfes
