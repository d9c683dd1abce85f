#include <trunkfes/optimization/lp.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <trunkfes/model/buffers.hpp>
#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string dims(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + " x " + std::to_string(c); }

void check_lp_input(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c, const Eigen::VectorXd& lower,
                    const Eigen::VectorXd& upper) {
  const Eigen::Index m = M.rows(), n = M.cols();
  if (b.size() != m || c.size() != n || lower.size() != n || upper.size() != n)
    throw InputError("solve_lp: M is " + dims(m, n) + ", b has " + std::to_string(b.size()) + " values, c " +
                     std::to_string(c.size()) + ", lower " + std::to_string(lower.size()) + ", upper " +
                     std::to_string(upper.size()) + " (expected b of M's rows, the others of its columns)");
  if (n == 0) throw InputError("solve_lp: no variables");
  if (!M.allFinite() || !b.allFinite() || !c.allFinite())
    throw InputError("solve_lp: M, b and c must be finite (a NaN or infinity was given)");
  for (Eigen::Index j = 0; j < n; ++j)
    if (!std::isfinite(lower[j]) || std::isnan(upper[j]) || upper[j] < lower[j])
      throw InputError("solve_lp: variable " + std::to_string(j) + " has bounds [" + std::to_string(lower[j]) + ", " +
                       std::to_string(upper[j]) + "] (expected a finite lower bound, not above the upper bound)");
}

// The simplex over the structural variables (0..n-1) and the artificial ones (n..n+m-1).
struct Simplex {
  LpWorkspace& ws;
  const LpOptions& options;
  int n, m;
  double feasibility;  // absolute, in the scaled rows
  int iterations = 0, iteration_limit;

  int variables() const { return n + m; }

  double column_dot(int j, const Eigen::VectorXd& v) const {
    if (j < n) return ws.M.col(j).dot(v);
    return ws.artificial_sign[j - n] * v[j - n];
  }

  // w = B^-1 (column j).
  void direction(int j) {
    if (j < n)
      ws.w.noalias() = ws.basis_inverse * ws.M.col(j);
    else
      ws.w = ws.basis_inverse.col(j - n) * ws.artificial_sign[j - n];
  }

  // A fresh basis inverse by Gauss-Jordan elimination with partial pivoting, and the basic
  // variables recomputed from it: B x_B = b - N x_N.
  void refactorize() {
    Eigen::MatrixXd& a = ws.basis;
    Eigen::MatrixXd& inv = ws.basis_inverse;
    for (int i = 0; i < m; ++i) {
      const int j = ws.head[static_cast<std::size_t>(i)];
      if (j < n)
        a.col(i) = ws.M.col(j);
      else {
        a.col(i).setZero();
        a(j - n, i) = ws.artificial_sign[j - n];
      }
    }
    inv.setIdentity();
    for (int k = 0; k < m; ++k) {
      Eigen::Index p = 0;
      const double largest = a.col(k).tail(m - k).cwiseAbs().maxCoeff(&p);
      p += k;
      if (!(largest > 1e-14)) throw SolverError("solve_lp: the simplex basis became singular (internal error)");
      if (p != k) {
        a.row(p).swap(a.row(k));
        inv.row(p).swap(inv.row(k));
      }
      const double pivot = a(k, k);
      a.row(k) /= pivot;
      inv.row(k) /= pivot;
      for (int i = 0; i < m; ++i) {
        const double f = a(i, k);
        if (i == k || f == 0.0) continue;
        a.row(i) -= f * a.row(k);
        inv.row(i) -= f * inv.row(k);
      }
    }
    ws.rhs = ws.b;
    for (int j = 0; j < variables(); ++j) {
      if (ws.row_of[static_cast<std::size_t>(j)] >= 0 || ws.x[j] == 0.0) continue;
      if (j < n)
        ws.rhs -= ws.M.col(j) * ws.x[j];
      else
        ws.rhs[j - n] -= ws.artificial_sign[j - n] * ws.x[j];
    }
    for (int i = 0; i < m; ++i) ws.x[ws.head[static_cast<std::size_t>(i)]] = inv.row(i).dot(ws.rhs);
  }

  // The nonbasic variable whose move improves c'x most (Dantzig), or the first (Bland); its
  // direction of move (+1 up from its lower bound, -1 down from its upper). -1 if none.
  int entering(bool bland, int& move) {
    for (int i = 0; i < m; ++i) ws.rhs[i] = ws.cost[ws.head[static_cast<std::size_t>(i)]];
    ws.y.noalias() = ws.basis_inverse.transpose() * ws.rhs;
    int q = -1;
    double best = 0.0;
    for (int j = 0; j < variables(); ++j) {
      if (ws.row_of[static_cast<std::size_t>(j)] >= 0 || ws.lower[j] == ws.upper[j]) continue;
      const double d = ws.cost[j] - column_dot(j, ws.y);
      const double tolerance = options.optimality_tolerance * (1.0 + std::abs(ws.cost[j]));
      int dir = 0;
      if (d > tolerance && ws.x[j] < ws.upper[j])
        dir = 1;
      else if (d < -tolerance && ws.x[j] > ws.lower[j])
        dir = -1;
      if (dir == 0) continue;
      if (bland) {
        move = dir;
        return j;
      }
      if (std::abs(d) > best) {
        best = std::abs(d);
        q = j;
        move = dir;
      }
    }
    return q;
  }

  // How far basic variable i may go when the entering one moves by t: x_B(i) changes by
  // delta t. Its room to its bound (+inf if none), widened by `slack`.
  double room(int i, double delta, double slack) const {
    const int j = ws.head[static_cast<std::size_t>(i)];
    if (delta < 0) return (ws.x[j] - ws.lower[j] + slack) / -delta;
    if (ws.upper[j] == kInf) return kInf;
    return (ws.upper[j] - ws.x[j] + slack) / delta;
  }

  // The ratio test for entering q moving by `move`: the step t and the leaving row (-1: q
  // flips to its other bound). Harris's two passes (the largest pivot among the rows that
  // block within the widened bounds) or, under Bland's rule, the textbook test with ties to
  // the smallest variable index. Returns false when nothing blocks (unbounded).
  bool ratio_test(int q, int move, bool bland, double& t, int& leave) {
    const double pivot_tolerance = options.pivot_tolerance * std::max(1.0, ws.w.lpNorm<Eigen::Infinity>());
    const double flip = ws.upper[q] - ws.lower[q];
    leave = -1;
    if (bland) {
      t = flip;
      for (int i = 0; i < m; ++i) {
        if (std::abs(ws.w[i]) <= pivot_tolerance) continue;
        const double r = std::max(0.0, room(i, -move * ws.w[i], 0.0));
        if (r < t || (r == t && leave >= 0 && ws.head[static_cast<std::size_t>(i)] < ws.head[static_cast<std::size_t>(leave)])) {
          t = r;
          leave = i;
        }
      }
      return t < kInf;
    }
    double theta = flip;
    for (int i = 0; i < m; ++i)
      if (std::abs(ws.w[i]) > pivot_tolerance) theta = std::min(theta, room(i, -move * ws.w[i], feasibility));
    if (theta == kInf) return false;
    theta = std::max(theta, 0.0);
    if (flip <= theta) {
      t = flip;
      return true;
    }
    double largest = 0.0;
    for (int i = 0; i < m; ++i) {
      if (std::abs(ws.w[i]) <= pivot_tolerance || room(i, -move * ws.w[i], 0.0) > theta) continue;
      if (std::abs(ws.w[i]) > largest) {
        largest = std::abs(ws.w[i]);
        leave = i;
      }
    }
    t = std::max(0.0, room(leave, -move * ws.w[leave], 0.0));
    return true;
  }

  // Moves entering q by t (x_B by -move t w), swaps it into the basis in row `leave` (if not
  // a bound flip) and updates the basis inverse (product form).
  void step(int q, int move, double t, int leave) {
    for (int i = 0; i < m; ++i) ws.x[ws.head[static_cast<std::size_t>(i)]] -= move * t * ws.w[i];
    if (leave < 0) {
      ws.x[q] = move > 0 ? ws.upper[q] : ws.lower[q];
      return;
    }
    ws.x[q] += move * t;
    const int out = ws.head[static_cast<std::size_t>(leave)];
    ws.x[out] = -move * ws.w[leave] < 0 ? ws.lower[out] : ws.upper[out];  // exactly on the bound it met
    ws.head[static_cast<std::size_t>(leave)] = q;
    ws.row_of[static_cast<std::size_t>(q)] = leave;
    ws.row_of[static_cast<std::size_t>(out)] = -1;
    ws.basis_inverse.row(leave) /= ws.w[leave];
    for (int i = 0; i < m; ++i)
      if (i != leave && ws.w[i] != 0.0) ws.basis_inverse.row(i) -= ws.w[i] * ws.basis_inverse.row(leave);
  }

  // Maximises cost'x from the current (bound-feasible) basis. False if unbounded. Ends on a
  // fresh factorization: optimality is confirmed on recomputed basics and duals.
  bool run() {
    int since_refactor = 0, degenerate = 0;
    refactorize();
    for (;;) {
      if (since_refactor >= options.refactor_every) {
        refactorize();
        since_refactor = 0;
      }
      const bool bland = degenerate >= options.degenerate_before_bland;
      int move = 0;
      const int q = entering(bland, move);
      if (q < 0) {
        if (since_refactor == 0) return true;
        refactorize();
        since_refactor = 0;
        continue;
      }
      direction(q);
      double t = 0.0;
      int leave = -1;
      if (!ratio_test(q, move, bland, t, leave)) return false;
      step(q, move, t, leave);
      if (leave >= 0) ++since_refactor;
      degenerate = t <= 1e-12 ? degenerate + 1 : 0;
      if (++iterations > iteration_limit)
        throw SolverError("solve_lp: no optimum after " + std::to_string(iteration_limit) + " simplex iterations (" + dims(m, n) +
                          " rows x columns; internal error)");
    }
  }
};

// Every buffer at this problem's size, before any is written (resize_buffer: an allocation
// failure leaves the workspace valid).
void size_workspace(LpWorkspace& ws, int m, int n) {
  resize_buffer(ws.M, m, n);
  resize_buffer(ws.b, m);
  resize_buffer(ws.row_scale, m);
  resize_buffer(ws.x, n + m);
  resize_buffer(ws.lower, n + m);
  resize_buffer(ws.upper, n + m);
  resize_buffer(ws.cost, n + m);
  resize_buffer(ws.artificial_sign, m);
  ws.head.resize(static_cast<std::size_t>(m));
  ws.row_of.resize(static_cast<std::size_t>(n) + static_cast<std::size_t>(m));
  resize_buffer(ws.basis_inverse, m, m);
  resize_buffer(ws.basis, m, m);
  resize_buffer(ws.y, m);
  resize_buffer(ws.w, m);
  resize_buffer(ws.rhs, m);
}

}  // namespace

void solve_lp(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper, LpWorkspace& ws, LpResult& result, const LpOptions& options) {
  check_lp_input(M, b, c, lower, upper);
  const int m = static_cast<int>(M.rows()), n = static_cast<int>(M.cols());
  size_workspace(ws, m, n);
  // Rows scaled to a largest entry of 1, so that the tolerances are relative to them.
  for (int i = 0; i < m; ++i) {
    const double s = M.row(i).lpNorm<Eigen::Infinity>();
    ws.row_scale[i] = s > 0.0 ? 1.0 / s : 1.0;
  }
  ws.M = ws.row_scale.asDiagonal() * M;
  ws.b = ws.row_scale.cwiseProduct(b);
  Simplex simplex{ws,
                  options,
                  n,
                  m,
                  options.feasibility_tolerance * (1.0 + ws.b.lpNorm<Eigen::Infinity>()),
                  0,
                  options.iteration_limit > 0 ? options.iteration_limit : 50 * (n + m) + 1000};

  // Phase 1: every variable at its lower bound, an artificial per row taking up the residual.
  ws.x.head(n) = lower;
  ws.lower.head(n) = lower;
  ws.upper.head(n) = upper;
  ws.rhs = ws.b;
  ws.rhs.noalias() -= ws.M * lower;
  ws.basis_inverse.setZero();
  for (int i = 0; i < m; ++i) {
    ws.artificial_sign[i] = ws.rhs[i] >= 0.0 ? 1.0 : -1.0;
    ws.x[n + i] = std::abs(ws.rhs[i]);
    ws.lower[n + i] = 0.0;
    ws.upper[n + i] = kInf;
    ws.head[static_cast<std::size_t>(i)] = n + i;
    ws.row_of[static_cast<std::size_t>(n) + static_cast<std::size_t>(i)] = i;
  }
  for (int j = 0; j < n; ++j) ws.row_of[static_cast<std::size_t>(j)] = -1;
  ws.cost.head(n).setZero();
  ws.cost.tail(m).setConstant(-1.0);
  if (!simplex.run()) throw SolverError("solve_lp: phase 1 unbounded (internal error)");

  result.iterations = simplex.iterations;
  resize_buffer(result.x, n);
  if (ws.x.tail(m).sum() > simplex.feasibility) {
    result.status = LpStatus::Infeasible;
    result.x.setConstant(std::numeric_limits<double>::quiet_NaN());
    result.objective = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  // Phase 2: the artificial variables held at zero (those still basic leave at the first pivot
  // their row takes part in), the true costs.
  ws.upper.tail(m).setZero();
  ws.cost.head(n) = c;
  ws.cost.tail(m).setZero();
  const bool bounded = simplex.run();
  result.iterations = simplex.iterations;
  if (!bounded) {
    result.status = LpStatus::Unbounded;
    result.x.setConstant(std::numeric_limits<double>::quiet_NaN());
    result.objective = kInf;
    return;
  }
  result.status = LpStatus::Optimal;
  result.x = ws.x.head(n).cwiseMax(lower).cwiseMin(upper);
  result.objective = c.dot(result.x);
}

}  // namespace trunkfes
