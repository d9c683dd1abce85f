// A linear program with equality rows and bounded variables:
//   maximise   c' x              (n variables)
//   subject to M x = b           (m equality rows)
//              lower <= x <= upper   (lower finite; upper finite or +inf)
// solved by the bounded-variable primal simplex method in two phases (Dantzig 1963, ch. 18;
// Chvatal 1983, Linear Programming, ch. 8): phase 1 drives m artificial variables to zero from
// a start with every x at its lower bound, phase 2 maximises c' x from the feasible basis. The
// basis inverse is kept dense (m x m, product-form updates, refactorized every few pivots and
// at the end): the problems this is for have a handful of rows (the seated study's equilibrium
// DOFs) and tens of columns. Pricing is Dantzig's largest reduced cost, the ratio test Harris's
// two-pass test; after a run of degenerate pivots Bland's rule takes over, which cannot cycle.
// Rows are scaled to a largest entry of 1 before solving; tolerances are in the scaled rows.
// (The study's maximum hand load is one: x = (u, L), M = [A g].)
#pragma once
#include <Eigen/Dense>
#include <vector>

namespace trunkfes {

enum class LpStatus { Optimal, Infeasible, Unbounded };

struct LpResult {
  LpStatus status = LpStatus::Infeasible;
  Eigen::VectorXd x;       // dim n: the optimal vertex (within its bounds) when Optimal; NaN otherwise
  double objective = 0.0;  // c' x when Optimal; NaN when Infeasible, +inf when Unbounded
  int iterations = 0;      // simplex pivots and bound flips, both phases
};

// Per-thread scratch: once sized for a problem's m and n, a solve of the same size allocates
// nothing (given an LpResult reused the same way).
struct LpWorkspace {
  // Scaled rows (m x n) and right-hand side; the row scales.
  Eigen::MatrixXd M;
  Eigen::VectorXd b, row_scale;
  // Every variable (n structural, then m artificial): value, bounds, cost of the current phase.
  Eigen::VectorXd x, lower, upper, cost;
  Eigen::VectorXd artificial_sign;  // dim m: artificial i's column is artificial_sign[i] e_i
  // The basis: which variable is basic in each row, and where each variable is (-1: nonbasic).
  std::vector<int> head, row_of;
  // Its inverse (m x m), the basis matrix when refactorizing, duals y (m), the entering
  // column's direction w = B^-1 M_q (m), and a scratch right-hand side (m).
  Eigen::MatrixXd basis_inverse, basis;
  Eigen::VectorXd y, w, rhs;
};

struct LpOptions {
  double feasibility_tolerance = 1e-9;  // on bounds and rows (scaled rows, relative to 1 + |b|)
  double optimality_tolerance = 1e-9;   // on reduced costs (relative to 1 + |c_j|)
  double pivot_tolerance = 1e-9;        // smallest |w_i| / max(1, |w|) a ratio test pivots on
  int refactor_every = 32;              // pivots between refactorizations of the basis inverse
  int degenerate_before_bland = 50;     // consecutive degenerate pivots before Bland's rule
  int iteration_limit = 0;              // 0: 50 (n + m) + 1000; beyond it, SolverError
};

// M (m x n), b (dim m), c, lower, upper (dim n). Throws InputError on inconsistent sizes,
// non-finite data, a lower bound that is not finite or above its upper bound; SolverError
// when the iteration limit is met (not met by any problem tested). Writes every field of
// `result` (its vector keeps its storage).
void solve_lp(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper, LpWorkspace& ws, LpResult& result, const LpOptions& options = {});

}  // namespace trunkfes
