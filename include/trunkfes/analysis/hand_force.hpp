// Hand force in every direction. At one posture of one case, the external
// forces on the hands (shared equally by the hand points, as the hand load is) with which the
// case still holds the posture form a convex polytope
//   P = { F : A u + G F = b for some 0 <= u <= 1 }
// A: the case's channel moments at full stimulation (dofs x channels), b: the required active
// moments without a load (N m), G: the moments about the equilibrium DOFs of 1 N along each axis
// of the hand-force frame (dofs x 3, N m per N). P is the preimage under G of the zonotope
// b - A [0, 1]^n. It is found exactly, from support LPs: max d'F over P (solve_lp, over x = (u, F)).
// The vertical hand load of the reference study is the ray F = (0, -L, 0): its largest L is where P
// meets the downward axis.
#pragma once
#include <array>
#include <limits>
#include <utility>
#include <vector>

#include <trunkfes/study/study.hpp>

namespace trunkfes {

// The axes hand forces are given in (unit vectors in ground): up is against gravity as the seat
// sees it, right is the seat frame's z axis (made normal to up), forward = up x right, so that
// (forward, up, right) is right-handed like OpenSim's (x, y, z).
struct HandForceFrame {
  Vec3 forward, up, right;
};
HandForceFrame hand_force_frame(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin);

// G: per equilibrium DOF, the moment of 1 N along forward, up and right, shared by the hand points
// (dofs x 3, N m per N; same sign convention as the hand load: A u + G F = required moments).
// Q is scratch (one hand point's generalized force).
void seated_hand_force_moments(const Model& model, const SeatedSetup& setup, const KinematicsWorkspace& kin, Eigen::VectorXd& Q,
                               Eigen::MatrixXd& G);

// Components are bounded at +-kHandForceLimit in the LPs; a polytope reaching it is unbounded.
inline constexpr double kHandForceLimit = 1e5;  // N

enum class HandForceStatus {
  Empty,      // no hand force holds the posture
  Bounded,    // the vertices are exact (to the LPs' tolerance)
  Unbounded,  // reaches kHandForceLimit: the vertices are those of P within the limit box
};

// Scratch of the support LPs of one posture (no allocation once sized).
struct HandForceWorkspace {
  Eigen::MatrixXd matrix;  // [A G]
  Eigen::VectorXd cost, lower, upper, rhs;
  LpWorkspace lp;
  LpResult result;
  int lp_count = 0;  // support LPs solved since the last prepare
};

// The forces of P with no lateral component, (forward, up) in N: a convex polygon, its vertices
// counter-clockwise (one vertex: a point, two: a segment). G2: dofs x 2 (forward, up).
struct HandForcePolygon {
  HandForceStatus status = HandForceStatus::Empty;
  std::vector<std::array<double, 2>> vertices;
  int lp_count = 0;     // support LPs it took
  double area() const;  // N^2
};
HandForcePolygon sagittal_hand_force_polygon(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G2, const Eigen::VectorXd& b,
                                             HandForceWorkspace& ws);

// P in 3D (forward, up, right; N): its vertices and its boundary as triangles (vertex indices,
// counter-clockwise seen from outside). `flat` when P has no interior (then only the vertices).
struct HandForcePolytope {
  HandForceStatus status = HandForceStatus::Empty;
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  bool flat = false;
  int lp_count = 0;
  double volume() const;  // N^3 (0 when flat)
};
HandForcePolytope hand_force_polytope(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                                      HandForceWorkspace& ws);

// The largest force the hands hold along each direction alone, when the case holds the posture
// unloaded (N; NaN otherwise, +inf when nothing limits it). Named by what the user does, the
// external force on the hands being the opposite: lift (a weight: the external force points down;
// equals the maximum hand load), push forward (the force on the hands points back), pull back
// (it points forward), push right and push left.
struct DirectionalHandForce {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double lift = kNone, push = kNone, pull = kNone, push_right = kNone, push_left = kNone;
};
DirectionalHandForce directional_hand_force(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                                            HandLoadLp& lp);

// One case at one grid posture.
struct HandForceAtPosture {
  bool held_unloaded = false;
  DirectionalHandForce directional;
  HandForcePolygon sagittal;
};

// [outputs] hand_force: the listed cases over the study grid (the sagittal polygon and the
// directional forces at every posture) and the 3D polytope at each of hand_force_postures.
struct HandForceCase {
  Case c;
  std::vector<HandForceAtPosture> grid;      // index = pitch_index * n_roll + roll_index
  std::vector<HandForcePolytope> polytopes;  // per hand_force_postures entry
};
struct HandForceStudy {
  std::vector<double> pitch_deg, roll_deg;
  std::vector<std::pair<double, double>> polytope_postures_deg;  // (pitch, roll)
  std::vector<HandForceCase> cases;
  long support_lps = 0;  // every support LP solved, all cases
};
// InputError naming the study file and outputs.hand_force_postures for a posture there (the plan's
// study settings) that maps outside the model's coordinate ranges (before any solve: the study
// checks it before it runs).
void check_hand_force_postures(const Model& model, const StudyPlan& plan);
// The listed cases of the plan (plan_subset's rule: case 1 too), over its grid and at its study's
// hand_force_postures. Results do not depend on `threads` (<= 0: OpenMP's default). InputError as
// run_study_streamed's and check_hand_force_postures's.
HandForceStudy run_hand_force(const Model& model, const StudyPlan& plan, const std::vector<int>& case_ids, int threads);

// The polytope of one case at one posture (trunk pitch and roll in rad), for `trunkfes posture`.
HandForcePolytope hand_force_polytope_at(const Model& model, const SeatedSetup& setup, const Case& c, double trunk_pitch_rad,
                                         double trunk_roll_rad, HandForceAtPosture* at = nullptr);

}  // namespace trunkfes
