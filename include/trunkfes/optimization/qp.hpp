// A convex QP with a diagonal Hessian and box bounds:
//   minimise   1/2 u' D u        (D diagonal, positive; n variables)
//   subject to A u = b           (m equality rows)
//              0 <= u <= 1
// solved exactly by the Goldfarb-Idnani dual active-set method (Goldfarb &
// Idnani 1983, Math Program 27:1-33). The dual method starts from the
// unconstrained minimum and adds violated constraints while keeping dual
// feasibility; it ends either at the optimum or with a constraint that no
// step can satisfy, which proves the problem infeasible (no failed solve).
// A semismooth Newton step on the dual decides most problems first, with a
// KKT certificate or a Farkas certificate of infeasibility (QpOptions).
// Equality rows that are zero or linearly dependent are handled first:
// consistent ones are dropped, inconsistent ones make the problem infeasible.
// (The study's static optimization is one: u the channel
// excitations, D their weights, A u = b the moment equalities.)
#pragma once
#include <Eigen/Dense>
#include <vector>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

enum class QpStatus { Optimal, Infeasible };

struct QpResult {
  QpStatus status = QpStatus::Infeasible;
  // Solution and multipliers when Optimal; when Infeasible, NaN (sizes n, m, n, n) and objective NaN.
  Eigen::VectorXd u;                   // the solution
  Eigen::VectorXd lambda;              // multipliers of the m equality rows (zero for dropped rows)
  Eigen::VectorXd mu_lower, mu_upper;  // multipliers of u >= 0 and u <= 1, both >= 0
  double objective = 0.0;              // 1/2 u' D u
  int iterations = 0;                  // dual active-set iterations (0: certified by the dual Newton fast path)
  int rank = 0;                        // independent equality rows used
  bool inconsistent_rows = false;      // infeasible because dependent rows disagree
  bool infeasible_by_farkas = false;   // infeasible, proved by the dual Newton step's Farkas certificate
};

// Per-thread scratch, reused between solves: once sized for a problem's n and m, a solve of the
// same size allocates nothing (given a QpResult reused the same way).
struct QpWorkspace {
  // Phase 1 (independent rows): the rows orthogonalized in place, the pivot row, the original
  // row of each pivot; the independent rows and their right-hand sides.
  Eigen::MatrixXd orthogonal;
  Eigen::RowVectorXd pivot;
  std::vector<int> rows;
  Eigen::MatrixXd Arows;
  Eigen::VectorXd brows;
  Eigen::VectorXd min_norm, min_norm_rhs;  // dependent rows: the minimum-norm solution of the kept ones
  // The dual Newton fast path: multipliers (rank), u, D^-1 A'lambda, residual and step (rank),
  // A'lambda, a trial lambda; A D^-1 (rank x n), the dual Hessian (rank x rank) and its factor.
  Eigen::VectorXd lambda, u, v, residual, step, s, trial;
  Eigen::MatrixXd AD, M;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  // Goldfarb-Idnani: J = L^-T Q (n x n), R (n x n+1), d = J' n_p, step directions z and r,
  // the iterate x, the active set's multipliers and constraint ids (-1-k for equality k,
  // 0..n-1 for u_i >= 0, n..2n-1 for u_i <= 1), a constraint's normal np, which bounds are
  // active, and the bounds held within the margin.
  Eigen::MatrixXd J, R;
  Eigen::VectorXd d, z, r, x, mult, np;
  std::vector<int> active;
  std::vector<char> is_active;
  std::vector<int> held;
};

struct QpOptions {
  double rank_tolerance = 1e-10;         // relative, for dropping dependent equality rows
  double feasibility_tolerance = 1e-12;  // absolute slack on the bounds
  // A bound the active constraints leave no step to satisfy (they fix u along it, as a square
  // system whose solution lies on the bound) counts as holding when violated by no more than this:
  // the rounding of the equality solve, not infeasibility. The returned u is clamped to [0, 1].
  double held_bound_margin = 1e-9;
  // Try a semismooth Newton step on the dual (one variable per equality row) first; it is used
  // only when it yields a KKT certificate (equality residual <= 1e-11 relative),
  // otherwise the dual active-set method decides (always, when infeasible).
  bool fast_path = true;
  // The fast path also proves infeasibility, by a Farkas certificate from its iterates (the dual of
  // an infeasible problem is unbounded): a lambda with b'lambda - sum_i max(0, (A'lambda)_i) = c
  // shows that every u in the box misses A u = b by at least c / |lambda|_1. It decides only when
  // that exceeds this margin times max(1, |b|_inf), far outside the tolerances above, so that it
  // agrees with the active-set method; nearer the boundary (or with 0) the active-set method decides.
  double infeasibility_margin = 1e-7;
};

// D (dim n), A (m x n), b (dim m). Throws InputError on inconsistent sizes or a weight <= 0.
// The first form writes into `result` (every field set; its vectors keep their storage).
void solve_qp(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, QpWorkspace& ws, QpResult& result,
              const QpOptions& options = {});
QpResult solve_qp(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, QpWorkspace& ws,
                  const QpOptions& options = {});

// Largest violation of the optimality conditions (stationarity, primal and
// dual feasibility, complementarity), for tests.
double qp_kkt_residual(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const QpResult& r);

}  // namespace trunkfes
