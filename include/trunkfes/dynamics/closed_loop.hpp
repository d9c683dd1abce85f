// The seated user under the posture controller: a case's exported table as
// feedforward from the desired posture, plus PD feedback on the measured trunk pitch and roll,
// the excitations saturated to [0, 1]; a scenario of a desired-posture trajectory and
// disturbances (a braking wheelchair's seat acceleration, a push at the shoulders); and the
// verdict, held or fell. Angles in radians inside, times in seconds. The scenario and the
// controller's settings are the user's (study/scenario.hpp, the study file's [simulation]).
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/seated_dynamics.hpp>
#include <trunkfes/study/scenario.hpp>
#include <trunkfes/study/study_file.hpp>

namespace trunkfes {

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
};

// Runs the scenario: the case's dynamics started at rest at the first desired posture with the
// table's excitations as activations; every controller period, the table at the desired posture
// plus the feedback, saturated; stops early when the user falls. InputError for a scenario
// without waypoints or with a non-positive duration, or a table of another case.
SimulationResult simulate_closed_loop(const Model& model, const SeatedSetup& setup, const ControllerTable& table,
                                      const Scenario& scenario, const ClosedLoopSettings& settings,
                                      const DynamicsSettings& dynamics);

}  // namespace trunkfes
