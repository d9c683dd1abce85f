// Inverse statics and static optimization at one seated posture (the reference study's method):
// required active moments about the equilibrium DOFs (the 4 free
// DOFs of the reference study's model; gravity, hand load and passive moments, joint level:
// each DOF alone), relative to the seat, the QP over the
// case's channels, the lumbar constraint moments, and the exact maximum hand
// load (an LP, solve_lp's simplex).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <trunkfes/optimization/lp.hpp>
#include <trunkfes/optimization/qp.hpp>
#include <trunkfes/optimization/recruitment.hpp>
#include <trunkfes/posture/posture.hpp>
#include <trunkfes/statics/passive_moments.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/case.hpp>
#include <trunkfes/study/strength_profile.hpp>

namespace trunkfes {

struct SubjectSettings {
  double stimulated_force_factor = 0.5;  // SCI: stimulated maximum force / Fmax
  HipPassiveMoment hip = hip_passive_sci();
  LumbosacralPassiveMoment lumbosacral = lumbosacral_passive_default();
  double femur_angle_rad = 64.0 * kDeg;
  double knee_flexion_rad = 64.0 * kDeg;
  // Whose strengths the model carries (applied to the loaded model by apply_strength_profile).
  StrengthProfile strength_profile = StrengthProfile::Seed;
};

// An equilibrium degree of freedom (Lambrecht et al. 2009's inverse statics): a
// direction in coordinate space, joint level (each coordinate moved alone,
// couplers not applied), e.g. pelvic pitch about the hip axis = hip flexion
// of both femurs together with the pelvis's own tilt. Its passive moment model.
enum class PassiveModel { None, Hip, LumbosacralFlexion, LumbosacralLateralBend, LumbosacralAxialTwist };
PassiveModel passive_model_by_name(const std::string& name);  // throws InputError listing the names

struct EquilibriumDof {
  std::string name;
  CoordinateCombination direction;  // its "angle" for a lumbosacral passive model: direction.of(q)
  PassiveModel passive = PassiveModel::None;
  CoordinateCombination hip_flexion, knee_flexion;  // the angles the hip passive model reads
};

// The seated setup by name, as a study file gives it.
struct SeatedSetupSettings {
  SeatedConfigurationSettings configuration;
  // The body fixed to the seat (with the femurs): gravity and the hand load
  // keep their direction in its frame, and every moment is taken relative to it
  // (as if it were ground), whatever the model's root.
  std::string seat_body = "ground";
  struct Dof {
    std::string name;
    CoordinateWeights direction;
    std::string passive = "none";
    CoordinateWeights hip_flexion, knee_flexion;
  };
  std::vector<Dof> equilibrium;
  // Where the hand load acts: frame paths (or names), or body names (the body's origin).
  std::vector<std::string> hand_load_points;
};

// Which coordinates, bodies and frames of the model play which role.
struct SeatedSetup {
  SeatedConfiguration configuration;
  int seat_body = 0;
  Mat3 seat_orientation_nominal = Mat3::Identity();  // seat body in ground at the nominal posture
  // Gravity (ground frame) at the nominal posture: the model's, turned by the seated pelvic tilt
  // about the pelvic pitch axis (the seat, femurs and pelvis lean back together).
  Vec3 gravity_nominal = Vec3(0.0, -9.80665, 0.0);
  std::vector<EquilibriumDof> dofs;
  struct LoadPoint {
    int body = 0;
    Vec3 point = Vec3::Zero();  // in the body
  };
  std::vector<LoadPoint> hand_points;  // the load is shared equally
  // The coupled lumbar joints: their coordinates coupled to the three lumbosacral
  // DOFs (flexion, bend, twist), with the DOF's sign, for constraint moments.
  struct Level {
    std::string name;
    int coordinate[3];
    double sign[3];
  };
  std::vector<Level> coupled_levels;
  // How the excitations of a held posture are chosen ([study] criterion): the QP's sum of squared
  // muscle stresses, or the sum of cubes or min-max (recruitment.hpp). Feasibility is the
  // same under each.
  RecruitmentCriterion criterion = RecruitmentCriterion::SumOfSquares;
  SubjectSettings subject;
};

// Channel: one excitation driving the listed muscles (indices into Model::muscles).
// Resolves the names; throws InputError naming what the model lacks.
SeatedSetup make_seated_setup(const Model& model, const SeatedSetupSettings& settings, const SubjectSettings& subject);

// Generalized forces about the equilibrium DOFs, relative to the seat body, at
// the pose in `kin` (Jacobians computed): of gravity (gravity_joint_level: gravity
// `pose_gravity` on every coordinate, from evaluate_pose; reused when it is
// the seat's), and of a unit downward load shared by the hand points.
// Into Q (per coordinate; no allocation once sized).
void seated_gravity_joint_level(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin,
                                const Eigen::VectorXd& gravity_joint_level, const Vec3& pose_gravity, Eigen::VectorXd& Q);
// Gravity (m/s^2, ground frame) as the seat sees it at the nominal posture.
Vec3 nominal_seat_gravity(const Model& model, const SeatedSetup& setup);
// Gravity's moment about each equilibrium DOF (N m), into `moment` (resized to the DOFs).
void seated_gravity_moment(const SeatedSetup& setup, const Eigen::VectorXd& seated_gravity_joint_level, Eigen::VectorXd& moment);
// The hand load's moment about each equilibrium DOF (N m per N), into `moment`; Q is scratch (one
// hand point's generalized force). No allocation once both are sized.
void seated_hand_load_moment(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin, Eigen::VectorXd& Q,
                             Eigen::VectorXd& moment);
Eigen::VectorXd seated_hand_load_moment(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin);
// The same for 1 N along `direction` (a unit vector in ground), shared by the hand points.
void seated_hand_force_moment(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin, const Vec3& direction,
                              Eigen::VectorXd& Q, Eigen::VectorXd& moment);
// Gravity (m/s^2, ground frame) as the seat sees it at the pose in `kin` (fixed in the seat's frame).
Vec3 seat_gravity(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin);
// Index into setup.dofs of the first equilibrium DOF with this passive model (the hip DOF,
// lumbosacral flexion, ...); InputError naming the model if there is none.
int equilibrium_dof_index(const Model& model, const SeatedSetup& setup, PassiveModel passive);
// The passive moment about an equilibrium DOF (N m; the passive moment models) at coordinates q.
double dof_passive_moment(const SeatedSetup& setup, const EquilibriumDof& dof, const std::vector<double>& q);
// Its potential energy (J, 0 where the moment is 0 for the lumbosacral springs): -d/d(DOF angle) of
// it is dof_passive_moment, for a DOF that moves one coordinate (what the simulation needs).
double dof_passive_energy(const SeatedSetup& setup, const EquilibriumDof& dof, const std::vector<double>& q);
// Moment arm of a muscle about an equilibrium DOF (m): sum of weight x joint-level moment arm.
double dof_moment_arm(const MuscleGeometryWorkspace& geometry, const EquilibriumDof& dof, int muscle);

// The static-optimization QP of one case at one evaluated posture (the reference study: minimise the sum of
// (F/Fmax)^2 subject to the moment equalities, excitations in [0, 1]):
//   minimise 1/2 u' diag(D) u  subject to  A u = b (the required moments), 0 <= u <= 1,
// over the channels that can pull there (D > 0; the others cannot take part).
struct ChannelQp {
  Eigen::MatrixXd channel_moment;  // dofs x channels: every case channel's moments at full stimulation (N m)
  Eigen::VectorXd channel_weight;  // channels: sum over its muscles of 2 (F/Fmax)^2 at full stimulation
  std::vector<int> used;           // the case channels that can pull, in order
  Eigen::MatrixXd A;               // dofs x used: their columns of channel_moment
  Eigen::VectorXd D;               // used: their weights
};

// What each muscle can do at an evaluated posture, whatever the case (every case's QP is built
// from it, so a posture's muscle states are computed once): per model muscle, the stimulated
// maximum active force (N), 2 (F/Fmax)^2 at full stimulation, and the moment about each
// equilibrium DOF at full stimulation (N m; dofs x muscles).
struct MuscleCapacity {
  std::vector<double> max_active_force, weight;
  Eigen::MatrixXd moment;
};
// Of the muscles listed (or every muscle when `muscles` is null), at the posture evaluated in
// `pose`; the others' entries are left as they were. No allocation once sized.
void muscle_capacity(const Model& model, const SeatedSetup& setup, const PoseWorkspace& pose, const std::vector<int>* muscles,
                     MuscleCapacity& capacity);

// The QP of case `c` from the muscles' capacity at a posture (SeatedWorkspace::capacity after
// evaluate_seated_posture), into `qp` (its buffers reused: no allocation once sized for this case).
void build_channel_qp(const Case& c, const MuscleCapacity& capacity, ChannelQp& qp);

// The maximum-hand-load LP of a case at a posture: the largest load L >= 0 with
// A u + L g = b, 0 <= u <= 1, over x = (u, L). Its data and scratch.
struct HandLoadLp {
  Eigen::VectorXd load_moment;        // g: per equilibrium DOF, of 1 N down shared by the hands (N m)
  Eigen::VectorXd generalized_force;  // scratch: one hand point's, per coordinate
  Eigen::MatrixXd matrix;             // [A g], dofs x (used channels + 1)
  Eigen::VectorXd cost, lower, upper;
  LpWorkspace workspace;
  LpResult result;
};

// That LP for channel moments A (dofs x channels), load moment g and required moments b (dim
// dofs), solved in `lp` (no allocation once sized): the largest L, -1 when even L = 0 cannot be
// held, +inf when the load asks nothing the channels must balance.
double max_hand_load(const Eigen::MatrixXd& A, const Eigen::VectorXd& g, const Eigen::VectorXd& b, HandLoadLp& lp);

// Per-thread workspace: buffers reused from posture to posture.
struct SeatedWorkspace {
  PoseWorkspace pose;
  QpWorkspace qp;
  QpResult qp_result;  // scratch of solve_evaluated_posture (its answer is copied into the PostureSolution)
  ChannelQp channel_qp;
  MuscleCapacity capacity;           // every muscle's, at the posture evaluated (evaluate_seated_posture)
  Eigen::VectorXd gravity;           // seated_gravity_joint_level at the posture evaluated
  HandLoadLp hand_load;              // scratch of HandLoad::Maximize
  Eigen::VectorXd criterion_weight;  // scratch of the sum-of-cubes criterion
  LpWorkspace min_max_lp;            // scratch of the min-max criterion
  explicit SeatedWorkspace(const Model& m) : pose(make_pose_workspace(m)) {}
};

// Posture -> coordinates, kinematics, muscle geometry (lengths, joint-level
// moment arms), and the gravity, passive and required active moments about
// the equilibrium DOFs, into sol (the part of solve_posture every case shares).
// Throws InputError (posture_range_error's message) for a posture
// whose angles are not finite or leave a coordinate's range.
void evaluate_seated_posture(const Model& model, const SeatedSetup& setup, double trunk_pitch_rad, double trunk_roll_rad,
                             SeatedWorkspace& ws, PostureSolution& sol);

// Whether a solve also finds the maximum hand load (an LP per posture).
enum class HandLoad { Skip, Maximize };

// The case's part of solve_posture, on the posture evaluate_seated_posture left
// in ws and sol (so one evaluation serves every case of a study).
void solve_evaluated_posture(const Model& model, const SeatedSetup& setup, const Case& c, SeatedWorkspace& ws,
                             PostureSolution& sol, HandLoad load = HandLoad::Maximize);

// Whether case `c` holds the posture evaluated into ws and `evaluated` (its required moments): the
// verdict of solve_evaluated_posture, from the same QP, without the forces, constraint moments
// and load the verdict does not need (the channel-set search asks millions of these).
bool holds_evaluated_posture(const Case& c, const PostureSolution& evaluated, SeatedWorkspace& ws);

// The invariant every feasible answer is checked against before it is
// reported: excitations u (per channel) finite and in [0, 1]
// (kExcitationSlack), and the moment equalities A u = b met within
// kMomentTolerance x max(1, |b|) N m. Returns "" or what is violated.
inline constexpr double kExcitationSlack = 1e-9, kMomentTolerance = 1e-6;
std::string feasible_solution_error(const Eigen::MatrixXd& A, const Eigen::VectorXd& u, const Eigen::VectorXd& b);

// Solves one posture for one case; HandLoad::Maximize adds the maximum-load LP.
// Throws SolverError if the QP's answer breaks that invariant.
PostureSolution solve_posture(const Model& model, const SeatedSetup& setup, const Case& c, double trunk_pitch_rad,
                              double trunk_roll_rad, SeatedWorkspace& ws, HandLoad load = HandLoad::Maximize);

}  // namespace trunkfes
