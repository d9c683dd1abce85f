// Inverse statics and static optimization at one seated posture (SPEC
// section 2): required active moments about the 4 free DOFs (gravity, hand
// load and passive moments, joint-level: each DOF alone), the QP over the
// case's channels, the lumbar constraint moments, and the exact maximum hand
// load (an LP, GLPK's simplex).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "optimization/qp.hpp"
#include "posture/posture.hpp"
#include "statics/passive_moments.hpp"
#include "statics/statics.hpp"

namespace trunkfes {

struct SubjectSettings {
  double stimulated_force_factor = 0.5;  // SCI: stimulated maximum force / Fmax
  HipPassiveMoment hip = hip_passive_sci();
  LumbosacralPassiveMoment lumbosacral = lumbosacral_passive_default();
  double femur_angle_rad = 64.0 * M_PI / 180.0;
  double knee_flexion_rad = 64.0 * M_PI / 180.0;
};

// Which coordinates and frames of the model play which role (SPEC section 1).
struct SeatedSetup {
  SeatedPostureMap posture;
  std::vector<int> femur_angle, knee_flexion;  // locked coordinates set from the subject
  std::vector<int> hand_frames;                // Model::frames indices; the load is shared equally
  std::vector<int> dofs;                       // the equilibrium DOFs: pelvic pitch, L5-S1 flexion, bend, twist
  // The coupled lumbar joints: their three coordinates (flexion, bend, twist), for constraint moments.
  struct Level {
    std::string name;
    int coordinate[3];
  };
  std::vector<Level> coupled_levels;
  SubjectSettings subject;
};

// Channel: one excitation driving the listed muscles (indices into Model::muscles).
struct Channel {
  std::string name;
  std::vector<int> muscles;
};

struct Case {
  int id = 0;
  std::string name;
  std::vector<Channel> channels;
};

struct PostureSolution {
  bool feasible = false;
  bool inconsistent_rows = false;
  double trunk_pitch = 0, trunk_roll = 0;  // rad
  Eigen::Vector4d required_moment = Eigen::Vector4d::Zero();  // active moments the muscles must give, N m
  Eigen::Vector4d gravity_moment = Eigen::Vector4d::Zero(), passive_moment = Eigen::Vector4d::Zero();
  Eigen::VectorXd excitation;  // per channel, [0, 1]
  Eigen::VectorXd force;       // per muscle, N (0 for muscles not in the case)
  std::vector<int> at_upper_bound, at_lower_bound;  // channels whose bound binds
  double objective = 0;        // sum over muscles of (F / Fmax)^2
  // Lumbar constraint moments (N m) at the coupled levels, per level and axis, with the passive
  // moment the L5-S1 stiffness model would give at that level's angle.
  Eigen::MatrixXd constraint_moment, constraint_passive;
  double max_load = 0;         // N, largest hand load still holdable (0 if not even unloaded)
  bool max_load_unbounded = false;
};

SeatedSetup make_seated_setup(const Model& model, const SeatedPostureSettings& posture, const SubjectSettings& subject,
                              const std::vector<std::string>& femur_angle, const std::vector<std::string>& knee_flexion,
                              const std::vector<std::string>& hand_frames);

// Per-thread workspace.
struct SeatedWorkspace {
  PoseWorkspace pose;
  QpWorkspace qp;
  Eigen::VectorXd D, b;
  Eigen::MatrixXd A;
  std::vector<double> q;
  explicit SeatedWorkspace(const Model& m) : pose(make_pose_workspace(m)) {}
};

// The QP of the last solve_posture over the channels that can pull (the others
// cannot take part): weights, moment columns, and which case channels they are.
struct ChannelQp {
  Eigen::VectorXd D;
  Eigen::MatrixXd A;
  std::vector<int> used;
};
ChannelQp channels_that_pull(const SeatedWorkspace& ws);

// Solves one posture for one case. `with_load` adds the maximum-load LP.
PostureSolution solve_posture(const Model& model, const SeatedSetup& setup, const Case& c, double trunk_pitch_rad,
                              double trunk_roll_rad, SeatedWorkspace& ws, bool with_load = true);

}  // namespace trunkfes
