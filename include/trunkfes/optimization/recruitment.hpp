// The muscle recruitment criteria a study may ask for beyond the default sum of squared muscle
// stresses: with u the channel excitations in [0, 1] and A u = b the
// moment equalities,
//   sum of cubes: minimise sum_k w_k u_k^3 (w_k = sum over the channel's muscles of (F/Fmax)^3 at
//                 full stimulation: Crowninshield & Brand 1981, J Biomech 14:793-801; AnyBody's
//                 common choice), strictly convex on u >= 0;
//   min-max:      minimise the largest excitation t = max_k u_k (the most fatigue-resistant: Rasmussen
//                 et al. 2001, J Biomech 34:409-415), an LP; its minimisers are not unique, so of
//                 them the least sum of squares (the default criterion) is taken: unique.
// All three have the same feasible set {u in [0, 1]^n : A u = b}, so a posture is held under one
// exactly when under the others; the QP (qp.hpp) decides feasibility and these are solved only for
// a feasible problem.
#pragma once
#include <Eigen/Dense>

#include <trunkfes/optimization/lp.hpp>
#include <trunkfes/optimization/qp.hpp>

namespace trunkfes {

enum class RecruitmentCriterion { SumOfSquares, SumOfCubes, MinMax };
inline constexpr const char* kRecruitmentCriterionNames[3] = {"sum_of_squares", "sum_of_cubes", "min_max"};

struct CubicResult {
  bool certified = false;  // u meets A u = b within 1e-10 max(1, |b|_inf) and is the dual's minimiser
  Eigen::VectorXd u;       // dim n
  Eigen::VectorXd lambda;  // dim m: multipliers of the equality rows
  double objective = 0;    // sum_k w_k u_k^3
  int iterations = 0;      // Newton steps on the dual
};

// Minimises sum_k w_k u_k^3 s.t. A u = b, 0 <= u <= 1 (w > 0, dim n; A m x n; b dim m) by Newton's
// method with a line search on the concave dual g(lambda) = b'lambda - sum_k phi_k((A'lambda)_k),
// phi_k(s) = max over u in [0, 1] of s u - w_k u^3: each u_k(lambda) = clamp(sqrt(s_k / 3 w_k), 0, 1)
// is stationary for its box by construction, so u(lambda) with A u = b is the optimum (a KKT
// certificate). `start`: excitations near the optimum (the sum-of-squares solution), from which the
// first multipliers are fitted. Not certified (certified = false) when no certificate is reached in
// 100 steps, for example on a problem feasible only on its boundary.
CubicResult solve_sum_of_cubes(const Eigen::VectorXd& w, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                               const Eigen::VectorXd& start);

struct MinMaxResult {
  bool solved = false;        // the LP found t* and the least-squares QP just above it was feasible
  double max_excitation = 0;  // max_k u_k of u: t* = min over the feasible set of max_k u_k, to 1e-8
  Eigen::VectorXd u;          // dim n: of the u with max_k u_k <= t*, the least 1/2 u' D u
};

// Min-max: t* by the LP  min t  s.t. A u = b, u_k - t + s_k = 0, 0 <= u <= 1, 0 <= t <= 1, s >= 0,
// then the QP of D (dim n, > 0) on u = t v, v in [0, 1]: A t v = b, with t = t* (1 + 1e-8) (1e-6
// if that is empty: the LP's t* lies on the boundary of the QP's set, to the LP's tolerance),
// capped at 1. For a feasible problem.
MinMaxResult solve_min_max(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, LpWorkspace& lp,
                           QpWorkspace& qp);

}  // namespace trunkfes
