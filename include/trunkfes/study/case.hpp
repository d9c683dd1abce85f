// A case: the stimulation channels of one muscle set, and what solving it at a posture gives.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace trunkfes {

// One stimulation channel: the muscles (model indices) one electrode drives together.
struct Channel {
  std::string name;
  std::vector<int> muscles;
};

// A case: its id and name in the study, and its channels (each side its own channels).
struct Case {
  int id = 0;
  std::string name;
  std::vector<Channel> channels;
};

// What solve_posture gives for a case at one seated posture.
struct PostureSolution {
  bool feasible = false;
  bool inconsistent_rows = false;
  double trunk_pitch = 0, trunk_roll = 0;  // rad
  Eigen::VectorXd required_moment;         // per equilibrium DOF: active moment the muscles must give, N m
  Eigen::VectorXd gravity_moment, passive_moment;
  Eigen::VectorXd excitation;                       // per channel, [0, 1]
  Eigen::VectorXd force;                            // per muscle, N (0 for muscles not in the case)
  std::vector<int> at_upper_bound, at_lower_bound;  // channels whose bound binds
  double objective = 0;                             // sum over muscles of (F / Fmax)^2
  // Lumbar constraint moments (N m) at the coupled levels, per level and axis, with the passive
  // moment the L5-S1 stiffness model would give at that level's angle.
  Eigen::MatrixXd constraint_moment, constraint_passive;
  double max_load = 0;  // N, largest hand load still holdable (0 if not even unloaded)
  bool max_load_unbounded = false;
};

}  // namespace trunkfes
