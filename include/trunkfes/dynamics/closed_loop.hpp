// The seated user under the posture controller (issue 16, section 2): a case's exported table as
// feedforward from the desired posture, plus PD feedback on the measured trunk pitch and roll,
// the excitations saturated to [0, 1]; a scenario of a desired-posture trajectory and
// disturbances (a braking wheelchair's seat acceleration, a push at the shoulders); and the
// verdict, held or fell. Angles in radians inside, times in seconds.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/seated_dynamics.hpp>

namespace trunkfes {

// A desired posture at a time; between waypoints the desired posture moves by a half-cosine
// (smooth start and stop, as a reach is), before the first and after the last it is held.
struct PostureWaypoint {
  double time = 0.0;               // s
  double pitch = 0.0, roll = 0.0;  // rad, the study's trunk pitch and roll
};

// A disturbance held constant from `start` for `duration`.
struct DisturbancePulse {
  double start = 0.0, duration = 0.0;  // s
  Vec3 value = Vec3::Zero();           // ground frame: m/s^2 (seat acceleration) or N (shoulder push)
};

struct Scenario {
  std::string name;
  double duration = 5.0;                 // s
  std::vector<PostureWaypoint> desired;  // at least one; the simulation starts at rest at the first
  std::vector<DisturbancePulse> seat_acceleration, shoulder_push;

  // The desired posture (rad) and its rate (rad/s) at time t.
  void desired_at(double t, double& pitch, double& roll, double& pitch_rate, double& roll_rate) const;
  Vec3 seat_acceleration_at(double t) const;  // the sum of the pulses active at t
  Vec3 shoulder_push_at(double t) const;
};

// The feedback law, on the posture as a pelvis and a thorax sensor measure it: each equilibrium
// DOF's error from the desired posture's DOF angles (the study's posture mapping, its
// pelvic-lumbar split and no twist) gives a corrective generalized force kp (desired - measured) +
// kd (desired rate - measured rate), with the pitch gains on the DOFs trunk pitch moves (pelvic
// and lumbar pitch) and the roll gains on those roll moves (twist is left to its passive
// stiffness); the channels' least-squares, minimum-norm excitation change at the desired posture
// makes those forces. Feedback on trunk pitch alone cannot hold the trunk: the pelvis and lumbar
// spine then fold against each other unseen (the fastest open-loop mode).
// The defaults come from a scan of case 8 held upright against 0.2 s pushes at the shoulders
// (docs/simulation.md): kp 150 to 1000 N m/rad, kd 20 to 80 N m s/rad.
struct FeedbackGains {
  double pitch_p = 600.0, pitch_d = 80.0;  // N m / rad, N m s / rad
  double roll_p = 600.0, roll_d = 80.0;
};

struct ClosedLoopSettings {
  double controller_period = 0.02;  // s: the controller's update interval (50 Hz)
  FeedbackGains gains;
  bool feedback = true;  // false: the table's feedforward alone (open loop)
  // Fell: the trunk's pitch or roll more than this from the desired posture (rad).
  double fall_limit = 0.5235987755982988;  // 30 deg
};

// One controller period's record (its start).
struct SimulationFrame {
  double time = 0.0;
  double pitch = 0.0, roll = 0.0, desired_pitch = 0.0, desired_roll = 0.0;  // rad
  std::vector<double> coordinates;                                          // every model coordinate (rad or m)
  Eigen::VectorXd excitation;    // per channel, what the controller commanded for the period
  Eigen::VectorXd activation;    // per channel, at the frame's time
  Eigen::VectorXd muscle_force;  // per case muscle (Case::channels order), N, at the frame's time
  bool outside_region = false;   // the table's lookup fell outside its region (nearest node used)
  Vec3 seat_acceleration = Vec3::Zero(), shoulder_push = Vec3::Zero();
};

struct SimulationResult {
  std::vector<SimulationFrame> frames;  // one per controller period, and the end
  bool fell = false;
  double fell_at = 0.0;                                // s, when fell
  double max_pitch_error = 0.0, max_roll_error = 0.0;  // rad, |desired - measured|
  double rms_pitch_error = 0.0, rms_roll_error = 0.0;
};

// Runs the scenario: the case's dynamics started at rest at the first desired posture with the
// table's excitations as activations; every controller period, the table at the desired posture
// plus the feedback, saturated; stops early when the user falls. InputError for a scenario
// without waypoints or with a non-positive duration, or a table of another case.
SimulationResult simulate_closed_loop(const Model& model, const SeatedSetup& setup, const ControllerTable& table,
                                      const Scenario& scenario, const ClosedLoopSettings& settings,
                                      const DynamicsSettings& dynamics);

}  // namespace trunkfes
