// The sum-of-cubes and min-max recruitment criteria against closed forms and
// independent solvers: IPOPT on the cubic, GLPK's simplex on the min-max LP; and their feasible
// set, which is the QP's.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include <trunkfes/optimization/ipopt_reference.hpp>
#include <trunkfes/optimization/recruitment.hpp>

#include "glpk_reference.hpp"

namespace trunkfes {
namespace {

TEST(Recruitment, ClosedForms) {
  // min u1^3 + 4 u2^3 s.t. u1 + u2 = 1: 3 u1^2 = 12 u2^2, u1 = 2 u2: u = (2/3, 1/3).
  Eigen::VectorXd w(2), b(1), start(2);
  w << 1.0, 4.0;
  Eigen::MatrixXd A(1, 2);
  A << 1.0, 1.0;
  b << 1.0;
  start << 0.5, 0.5;
  CubicResult c = solve_sum_of_cubes(w, A, b, start);
  ASSERT_TRUE(c.certified);
  EXPECT_NEAR(c.u[0], 2.0 / 3.0, 1e-10);
  EXPECT_NEAR(c.u[1], 1.0 / 3.0, 1e-10);
  EXPECT_NEAR(c.objective, 8.0 / 27.0 + 4.0 / 27.0, 1e-10);
  // Saturation: u1 + 0.1 u2 = 1.05 with equal weights: u1 = 1, u2 = 0.5.
  A << 1.0, 0.1;
  b << 1.05;
  w << 1.0, 1.0;
  c = solve_sum_of_cubes(w, A, b, start);
  ASSERT_TRUE(c.certified);
  EXPECT_NEAR(c.u[0], 1.0, 1e-12);
  EXPECT_NEAR(c.u[1], 0.5, 1e-9);
  // Min-max of u1 + u2 = 1 is 1/2 each; of u1 + 3 u2 = 2, u = (1/2, 1/2) (t* = 1/2).
  LpWorkspace lp;
  QpWorkspace qp;
  Eigen::VectorXd D = Eigen::VectorXd::Ones(2);
  A << 1.0, 1.0;
  b << 1.0;
  MinMaxResult mm = solve_min_max(D, A, b, lp, qp);
  ASSERT_TRUE(mm.solved);
  EXPECT_NEAR(mm.max_excitation, 0.5, 1e-8);
  EXPECT_NEAR(mm.u[0], 0.5, 1e-8);
  A << 1.0, 3.0;
  b << 2.0;
  mm = solve_min_max(D, A, b, lp, qp);
  ASSERT_TRUE(mm.solved);
  EXPECT_NEAR(mm.u[0], 0.5, 1e-7);
  EXPECT_NEAR(mm.u[1], 0.5, 1e-7);
  // Min-max ties: u1 + u2 + u3 = 1 with u3 alone able to reach... every u_k = 1/3; then of
  // u1 + u2 = 0.2 (u3 free): t* = 0.1 and u3 = 0, the least squares.
  Eigen::MatrixXd A3(1, 3);
  A3 << 1.0, 1.0, 0.0;
  Eigen::VectorXd b1(1), D3 = Eigen::VectorXd::Ones(3);
  b1 << 0.2;
  mm = solve_min_max(D3, A3, b1, lp, qp);
  ASSERT_TRUE(mm.solved);
  EXPECT_NEAR(mm.max_excitation, 0.1, 1e-8);
  EXPECT_NEAR(mm.u[2], 0.0, 1e-12);
}

// Random feasible problems the size of the seated study's (up to 36 channels, 4 moment rows), some
// with channels at their bounds and some within 1e-4 of the reachable set's boundary.
struct Feasible {
  Eigen::VectorXd w;
  Eigen::MatrixXd A;
  Eigen::VectorXd b, u0;
};

Feasible random_feasible(std::mt19937_64& rng, int kind) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Feasible f;
  const int n = 2 + static_cast<int>(rng() % 35), m = 1 + static_cast<int>(rng() % 4);
  f.w.resize(n);
  for (int i = 0; i < n; ++i) f.w[i] = 0.05 + 2.0 * uni(rng);
  f.A.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) f.A(i, j) = 50.0 * gauss(rng);
  f.u0.resize(n);
  for (int j = 0; j < n; ++j) f.u0[j] = uni(rng);
  if (kind == 1)
    for (int j = 0; j < n; ++j)
      if (rng() % 3 == 0) f.u0[j] = static_cast<double>(rng() % 2);
  if (kind == 2) {  // 1e-4 inside the boundary along a random direction
    Eigen::VectorXd y(m), vertex(n);
    for (int i = 0; i < m; ++i) y[i] = gauss(rng);
    for (int j = 0; j < n; ++j) vertex[j] = y.dot(f.A.col(j)) > 0 ? 1.0 : 0.0;
    f.u0 = Eigen::VectorXd::Constant(n, 0.5) + (1.0 - 1e-4) * (vertex - Eigen::VectorXd::Constant(n, 0.5));
  }
  f.b = f.A * f.u0;
  return f;
}

// The cubic: certified on every feasible problem, its KKT conditions met, and its objective
// IPOPT's to 1e-6 (never above it: ours is certified optimal). Its feasible set is the QP's.
TEST(Recruitment, SumOfCubesAgainstIpopt) {
  QpWorkspace ws;
  int compared = 0;
  double worst = 0;
  for (int k = 0; k < 600; ++k) {
    std::mt19937_64 rng(1981 + static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull);
    const Feasible f = random_feasible(rng, k % 3);
    const QpResult q = solve_qp(f.w, f.A, f.b, ws);
    ASSERT_EQ(q.status, QpStatus::Optimal) << k;  // feasible by construction: the same set
    const CubicResult c = solve_sum_of_cubes(f.w, f.A, f.b, q.u);
    ASSERT_TRUE(c.certified) << "instance " << k << " (kind " << k % 3 << "): " << c.iterations << " steps";
    const double scale = std::max(1.0, f.b.lpNorm<Eigen::Infinity>());
    EXPECT_LE((f.A * c.u - f.b).lpNorm<Eigen::Infinity>(), 1e-10 * scale);
    EXPECT_GE(c.u.minCoeff(), 0.0);
    EXPECT_LE(c.u.maxCoeff(), 1.0);
    // Stationarity by construction: 3 w u^2 = A'lambda where 0 < u < 1, A'lambda <= 0 at 0, >= 3 w at 1.
    const Eigen::VectorXd s = f.A.transpose() * c.lambda;
    for (Eigen::Index j = 0; j < c.u.size(); ++j) {
      if (c.u[j] > 0 && c.u[j] < 1) {
        EXPECT_NEAR(3 * f.w[j] * c.u[j] * c.u[j], s[j], 1e-9 * std::max(1.0, std::abs(s[j])));
      } else if (c.u[j] == 0) {
        EXPECT_LE(s[j], 0.0);
      } else {
        EXPECT_GE(s[j], 3 * f.w[j] * (1 - 1e-12));
      }
    }
    if (k % 3 == 2 || f.A.rows() > f.A.cols()) continue;  // IPOPT on the interior problems
    const IpoptQpResult ip = solve_sum_of_cubes_ipopt(f.w, f.A, f.b);
    if (!ip.solved) continue;
    ++compared;
    const double rel = (ip.objective - c.objective) / std::max(1e-3, std::abs(ip.objective));
    worst = std::max(worst, std::abs(rel));
    EXPECT_GE(rel, -1e-8) << "IPOPT below ours at instance " << k;
    EXPECT_LE(rel, 1e-6) << "instance " << k;
  }
  std::cout << "sum of cubes: " << compared << " compared with IPOPT, worst relative difference " << worst << "\n";
  EXPECT_GT(compared, 300);
}

// Min-max: t* equals GLPK's LP optimum; the excitations meet the moments, stay within t*, and are
// the least sum of squares among those.
TEST(Recruitment, MinMaxAgainstGlpk) {
  QpWorkspace ws;
  LpWorkspace lp;
  for (int k = 0; k < 600; ++k) {
    std::mt19937_64 rng(2001 + static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull);
    const Feasible f = random_feasible(rng, k % 3);
    const Eigen::Index n = f.A.cols(), m = f.A.rows();
    const MinMaxResult mm = solve_min_max(f.w, f.A, f.b, lp, ws);
    ASSERT_TRUE(mm.solved) << k;
    // GLPK on the same LP: maximise -t over (u, t, slack).
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m + n, 2 * n + 1);
    M.topLeftCorner(m, n) = f.A;
    M.bottomLeftCorner(n, n).setIdentity();
    M.col(n).tail(n).setConstant(-1.0);
    M.bottomRightCorner(n, n).setIdentity();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + n), c = Eigen::VectorXd::Zero(2 * n + 1);
    rhs.head(m) = f.b;
    c[n] = -1.0;
    Eigen::VectorXd lo = Eigen::VectorXd::Zero(2 * n + 1);
    Eigen::VectorXd up = Eigen::VectorXd::Constant(2 * n + 1, std::numeric_limits<double>::infinity());
    up.head(n + 1).setOnes();
    const auto g = test::glpk_solve_lp(M, rhs, c, lo, up);
    ASSERT_EQ(g.primal_status, GLP_FEAS) << k;
    const double t_glpk = -g.objective;
    EXPECT_NEAR(mm.max_excitation, t_glpk, 1e-6 * std::max(1e-3, t_glpk)) << k;
    const double scale = std::max(1.0, f.b.lpNorm<Eigen::Infinity>());
    EXPECT_LE((f.A * mm.u - f.b).lpNorm<Eigen::Infinity>(), 1e-8 * scale) << k;
    EXPECT_LE(mm.u.maxCoeff(), t_glpk * (1 + 1e-6) + 1e-12) << k;
    // The least squares within t*: no other u within the bound has a lower objective; u0 scaled
    // into the bound is one candidate when it fits.
    if (f.u0.maxCoeff() <= mm.max_excitation) {
      EXPECT_LE(mm.u.dot(f.w.cwiseProduct(mm.u)), f.u0.dot(f.w.cwiseProduct(f.u0)) * (1 + 1e-9)) << k;
    }
  }
}

}  // namespace
}  // namespace trunkfes
