// The sum-of-cubes and min-max recruitment criteria (recruitment.hpp).
#include <trunkfes/optimization/recruitment.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

// u_k(s_k) = argmax over [0, 1] of s u - w u^3, and phi_k(s_k) its value.
double cubic_response(double s, double w) { return s <= 0.0 ? 0.0 : std::min(1.0, std::sqrt(s / (3.0 * w))); }
double cubic_conjugate(double s, double w) {
  if (s <= 0.0) return 0.0;
  if (s >= 3.0 * w) return s - w;
  return 2.0 / 3.0 * s * std::sqrt(s / (3.0 * w));
}

}  // namespace

CubicResult solve_sum_of_cubes(const Eigen::VectorXd& w, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                               const Eigen::VectorXd& start) {
  const Eigen::Index n = A.cols(), m = A.rows();
  if (w.size() != n || b.size() != m || start.size() != n) throw InputError("solve_sum_of_cubes: inconsistent sizes");
  if (!(w.minCoeff() > 0.0)) throw InputError("solve_sum_of_cubes: the weights w must be positive");
  CubicResult r;
  const double tol = 1e-10 * std::max(1.0, b.lpNorm<Eigen::Infinity>());
  // First multipliers: those whose responses best give `start` (least squares A' lambda = 3 w start^2).
  const Eigen::VectorXd target = (3.0 * w.array() * start.array().max(0.0).square()).matrix();
  const Eigen::MatrixXd AAt = A * A.transpose();
  Eigen::VectorXd lambda = AAt.completeOrthogonalDecomposition().solve(A * target);
  if (!lambda.allFinite()) lambda.setZero(m);
  Eigen::VectorXd s(n), u(n), residual(m), step(m), trial(m);
  Eigen::MatrixXd H(m, m);
  auto dual = [&](const Eigen::VectorXd& l) {
    const Eigen::VectorXd sl = A.transpose() * l;
    double g = b.dot(l);
    for (Eigen::Index k = 0; k < n; ++k) g -= cubic_conjugate(sl[k], w[k]);
    return g;
  };
  double g = dual(lambda);
  for (int it = 0; it <= 100; ++it) {
    s.noalias() = A.transpose() * lambda;
    for (Eigen::Index k = 0; k < n; ++k) u[k] = cubic_response(s[k], w[k]);
    residual = b - A * u;  // the dual's gradient
    if (residual.lpNorm<Eigen::Infinity>() <= tol) {
      r.certified = true;
      r.iterations = it;
      break;
    }
    if (it == 100) break;
    // Newton: the dual's curvature is A diag(du/ds) A', du/ds = 1 / (6 w u) for free channels.
    H.setZero();
    for (Eigen::Index k = 0; k < n; ++k)
      if (u[k] > 0.0 && u[k] < 1.0) H.noalias() += A.col(k) * A.col(k).transpose() / (6.0 * w[k] * u[k]);
    // Directions no free channel moves are followed along the gradient (a tiny ridge keeps the
    // factor regular; the line search sizes the step).
    const double ridge = 1e-12 * std::max(1.0, H.diagonal().maxCoeff());
    H.diagonal().array() += ridge;
    step = H.ldlt().solve(residual);
    if (!step.allFinite() || !(residual.dot(step) > 0.0)) step = residual;
    // The step is taken when it raises the dual enough (Armijo) or, near the optimum where the
    // dual's change is below its rounding, when it shrinks the residual (the dual's gradient).
    double t = 1.0;
    bool moved = false;
    const double norm = residual.norm();
    for (int ls = 0; ls < 60; ++ls, t *= 0.5) {
      trial = lambda + t * step;
      const double gt = dual(trial);
      const Eigen::VectorXd st = A.transpose() * trial;
      Eigen::VectorXd ut(n);
      for (Eigen::Index k = 0; k < n; ++k) ut[k] = cubic_response(st[k], w[k]);
      const bool smaller = (b - A * ut).norm() <= (1.0 - 1e-4 * t) * norm;
      if (gt >= g + 1e-4 * t * residual.dot(step) || (gt >= g - 1e-12 * std::max(1.0, std::abs(g)) && smaller)) {
        g = gt;
        moved = true;
        break;
      }
    }
    if (!moved) {
      r.iterations = it;
      break;  // no ascent left at this precision: not certified
    }
    lambda = trial;
  }
  r.u = u;
  r.lambda = lambda;
  r.objective = (w.array() * u.array().cube()).sum();
  return r;
}

MinMaxResult solve_min_max(const Eigen::VectorXd& D, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, LpWorkspace& lp,
                           QpWorkspace& qp) {
  const Eigen::Index n = A.cols(), m = A.rows();
  if (D.size() != n || b.size() != m) throw InputError("solve_min_max: inconsistent sizes");
  // x = (u, t, slack): A u = b; u_k - t + slack_k = 0.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m + n, 2 * n + 1);
  M.topLeftCorner(m, n) = A;
  M.bottomLeftCorner(n, n).setIdentity();
  M.col(n).tail(n).setConstant(-1.0);
  M.bottomRightCorner(n, n).setIdentity();
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + n);
  rhs.head(m) = b;
  Eigen::VectorXd cost = Eigen::VectorXd::Zero(2 * n + 1), lower = Eigen::VectorXd::Zero(2 * n + 1);
  cost[n] = -1.0;  // maximise -t
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(2 * n + 1, std::numeric_limits<double>::infinity());
  upper.head(n + 1).setOnes();
  LpResult lr;
  solve_lp(M, rhs, cost, lower, upper, lp, lr);
  MinMaxResult out;
  if (lr.status != LpStatus::Optimal) return out;
  // Of the excitations within t*, the least sum of squares: the QP on u = t v, v in [0, 1], t just
  // above t* (the LP's t* is exact to its tolerance, 1e-9; at t* itself the QP's set may be empty).
  for (const double margin : {1e-8, 1e-6}) {
    const double t = std::min(1.0, std::max(lr.x[n] * (1.0 + margin), 1e-12));
    const Eigen::MatrixXd At = t * A;
    const QpResult q = solve_qp(D, At, b, qp);
    if (q.status != QpStatus::Optimal) continue;
    out.u = t * q.u;
    out.max_excitation = out.u.maxCoeff();
    out.solved = true;
    return out;
  }
  return out;
}

}  // namespace trunkfes
