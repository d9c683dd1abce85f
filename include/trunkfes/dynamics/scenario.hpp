// What a simulation is asked to do: a desired-posture trajectory and disturbances, as a scenario
// file gives them (setup/scenario_file.hpp reads and checks it); the controller's settings are
// the closed loop's (closed_loop.hpp).
//
//   name = "push at the shoulders"
//   duration_s = 3.0
//   [[desired]]            # waypoints: time_s, pitch_deg, roll_deg (the study's posture)
//   time_s = 0.0
//   pitch_deg = 0.0
//   [[shoulder_push]]      # and [[seat_acceleration]]: start_s, duration_s and any of
//   start_s = 0.5          # forward_n / up_n / right_n (forward_m_s2 / up_m_s2 / right_m_s2)
//   duration_s = 0.2
//   forward_n = 20.0
#pragma once
#include <string>
#include <vector>

#include <trunkfes/model/model.hpp>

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
  // (forward, up, right) in the world, up against gravity and right the model's z (the pitch
  // axis), whatever the seated pelvic tilt does to the model's ground frame: m/s^2 (seat
  // acceleration) or N (shoulder push).
  Vec3 value = Vec3::Zero();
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

}  // namespace trunkfes
