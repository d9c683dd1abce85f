// The static-optimization QP solver against independent solvers: the
// feasible/infeasible verdict against GLPK's simplex (an LP feasibility
// problem), the optimum against IPOPT, and KKT residuals, on 10,000 random
// instances including degenerate ones; plus closed-form cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>

#include <trunkfes/optimization/ipopt_reference.hpp>
#include <trunkfes/optimization/qp.hpp>

#include "glpk_reference.hpp"

namespace trunkfes {
namespace {

// Is there u in [0,1]^n with A u = b? (GLPK, zero objective; exact enough for instances kept
// at least 1e-6 away from the feasibility boundary.)
bool glpk_feasible(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const auto n = A.cols();
  return test::glpk_solve_lp(A, b, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n)).primal_status ==
         GLP_FEAS;
}

// ------------------------------------------------------------ instances
struct Instance {
  Eigen::VectorXd D;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  const char* kind;
  bool expect_feasible_known = false, expect_feasible = false;
};

Instance random_instance(std::mt19937_64& rng, int index) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Instance in;
  const int n = 1 + static_cast<int>(rng() % 36);
  const int m = 1 + static_cast<int>(rng() % 4);
  in.D.resize(n);
  for (int i = 0; i < n; ++i) in.D[i] = (rng() % 5 == 0) ? 1.0 : 0.05 + 2.0 * uni(rng);
  in.A.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) in.A(i, j) = 50.0 * gauss(rng);
  // Degenerate structure: zero columns, duplicated columns, a zero row, a dependent row.
  if (rng() % 4 == 0) in.A.col(rng() % n).setZero();
  if (n > 1 && rng() % 4 == 0) in.A.col(rng() % n) = in.A.col(rng() % n);
  if (m > 1 && rng() % 6 == 0) in.A.row(rng() % m).setZero();
  if (m > 2 && rng() % 6 == 0) in.A.row(m - 1) = 0.7 * in.A.row(0) - 1.3 * in.A.row(1);
  // Right-hand sides.
  Eigen::VectorXd u(n);
  for (int j = 0; j < n; ++j) u[j] = uni(rng);
  const int kind = index % 5;
  if (kind == 0) {  // strictly inside
    in.b = in.A * u;
    in.kind = "feasible";
  } else if (kind == 1) {  // activations at their bounds (0 or 1) for a third of the channels
    for (int j = 0; j < n; ++j)
      if (rng() % 3 == 0) u[j] = static_cast<double>(rng() % 2);
    in.b = in.A * u;
    in.kind = "at bounds";
  } else if (kind == 2 || kind == 3) {
    // On the boundary of the reachable set along a random direction y (the support point:
    // u_j = 1 where y.A_j > 0), then moved 1e-4 of the way in (barely feasible) or out (barely infeasible).
    Eigen::VectorXd y(m);
    for (int i = 0; i < m; ++i) y[i] = gauss(rng);
    Eigen::VectorXd vertex(n);
    for (int j = 0; j < n; ++j) vertex[j] = y.dot(in.A.col(j)) > 0 ? 1.0 : 0.0;
    const Eigen::VectorXd boundary = in.A * vertex, centre = in.A * Eigen::VectorXd::Constant(n, 0.5);
    const double f = kind == 2 ? 1.0 - 1e-4 : 1.0 + 1e-4;
    in.b = centre + f * (boundary - centre);
    in.kind = kind == 2 ? "barely feasible" : "barely infeasible";
    // Beyond the support point along (boundary - centre) the set is left only if that segment
    // is not inside a face; the verdict is left to GLPK unless the projection proves it.
    const double h = y.dot(boundary), proj = y.dot(in.b);
    if (kind == 3 && proj > h + 1e-9 * std::max(1.0, std::abs(h))) {
      in.expect_feasible_known = true;
      in.expect_feasible = false;
    }
    if (kind == 2) {
      in.expect_feasible_known = true;  // a convex combination of two reachable points
      in.expect_feasible = true;
    }
  } else {  // random target: often infeasible
    in.b.resize(m);
    for (int i = 0; i < m; ++i) in.b[i] = 60.0 * std::sqrt(static_cast<double>(n)) * gauss(rng);
    in.kind = "random";
  }
  if (kind == 0 || kind == 1) {
    in.expect_feasible_known = true;
    in.expect_feasible = true;
  }
  return in;
}

// One QpResult reused (the allocation-free form): an infeasible solve after an optimal one leaves
// NaN, nothing of the earlier solution; an optimal one sets every field as a fresh result has it.
TEST(QpSolver, ReusedResultKeepsNothingOfTheLastSolve) {
  QpWorkspace ws;
  Eigen::VectorXd D(2);
  D << 1.0, 3.0;
  Eigen::MatrixXd A(1, 2);
  A << 1.0, 1.0;
  Eigen::VectorXd b(1);
  b << 1.0;
  QpResult r;
  solve_qp(D, A, b, ws, r);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_NEAR(r.u[0], 0.75, 1e-15);
  b << 2.5;  // out of reach
  solve_qp(D, A, b, ws, r);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  ASSERT_EQ(r.u.size(), 2);
  EXPECT_TRUE(std::isnan(r.u[0]) && std::isnan(r.u[1]) && std::isnan(r.lambda[0]) && std::isnan(r.objective));
  EXPECT_TRUE(std::isnan(r.mu_lower[1]) && std::isnan(r.mu_upper[1]));
  b << 1.05;  // saturates u1: the active-set path, not the dual Newton one alone
  A << 1.0, 0.1;
  solve_qp(D, A, b, ws, r);
  const QpResult fresh = solve_qp(D, A, b, ws);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_EQ(r.u, fresh.u);
  EXPECT_EQ(r.lambda, fresh.lambda);
  EXPECT_EQ(r.mu_lower, fresh.mu_lower);
  EXPECT_EQ(r.mu_upper, fresh.mu_upper);
  EXPECT_EQ(r.objective, fresh.objective);
  EXPECT_EQ(r.iterations, fresh.iterations);
  EXPECT_EQ(r.rank, fresh.rank);
  EXPECT_FALSE(r.inconsistent_rows);
}

TEST(QpSolver, ClosedForms) {
  QpWorkspace ws;
  // min 1/2 (u1^2 + u2^2) s.t. u1 + u2 = 1: u = (0.5, 0.5).
  Eigen::VectorXd D(2);
  D << 1.0, 1.0;
  Eigen::MatrixXd A(1, 2);
  A << 1.0, 1.0;
  Eigen::VectorXd b(1);
  b << 1.0;
  auto r = solve_qp(D, A, b, ws);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_NEAR(r.u[0], 0.5, 1e-15);
  EXPECT_NEAR(r.objective, 0.25, 1e-15);
  // Weighted: D = (1, 3): u = (3/4, 1/4).
  D << 1.0, 3.0;
  r = solve_qp(D, A, b, ws);
  EXPECT_NEAR(r.u[0], 0.75, 1e-15);
  EXPECT_NEAR(r.u[1], 0.25, 1e-15);
  // Needs saturation: u1 + 0.1 u2 = 1.05 with D = (1, 1): u1 = 1, u2 = 0.5.
  A << 1.0, 0.1;
  b << 1.05;
  D << 1.0, 1.0;
  r = solve_qp(D, A, b, ws);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_NEAR(r.u[0], 1.0, 1e-14);
  EXPECT_NEAR(r.u[1], 0.5, 1e-14);
  EXPECT_GT(r.mu_upper[0], 0.0);  // the bound binds
  // Out of reach: u1 + u2 = 2.5 cannot hold with u <= 1.
  A << 1.0, 1.0;
  b << 2.5;
  EXPECT_EQ(solve_qp(D, A, b, ws).status, QpStatus::Infeasible);
  // Exactly at the corner: u = (1, 1).
  b << 2.0;
  r = solve_qp(D, A, b, ws);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_NEAR(r.u[0], 1.0, 1e-14);
  // A zero row with a zero target is dropped; with a non-zero target it is infeasible.
  Eigen::MatrixXd A2(2, 2);
  A2 << 1.0, 1.0, 0.0, 0.0;
  Eigen::VectorXd b2(2);
  b2 << 1.0, 0.0;
  r = solve_qp(D, A2, b2, ws);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  EXPECT_EQ(r.rank, 1);
  b2 << 1.0, 0.3;
  r = solve_qp(D, A2, b2, ws);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(r.inconsistent_rows);
  EXPECT_THROW(solve_qp(Eigen::VectorXd::Zero(2), A, b, ws), InputError);
}

// The dual Newton step's Farkas certificate decides only what the active-set method decides too:
// well outside the reachable set at once, and not within the margin of its boundary.
TEST(QpSolver, FarkasCertificateOnlyFarFromTheBoundary) {
  QpWorkspace ws;
  Eigen::VectorXd D(2), b(1);
  D << 1.0, 1.0;
  Eigen::MatrixXd A(1, 2);
  A << 1.0, 1.0;
  b << 2.5;  // every u in the box misses by 0.5
  QpResult r = solve_qp(D, A, b, ws);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(r.infeasible_by_farkas);
  b << 2.0 + 1e-9;  // misses by 1e-9: inside the margin, the active-set method decides
  r = solve_qp(D, A, b, ws);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_FALSE(r.infeasible_by_farkas);
  QpOptions exact;
  exact.infeasibility_margin = 0.0;  // off: the same verdict the long way
  b << 2.5;
  r = solve_qp(D, A, b, ws, exact);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_FALSE(r.infeasible_by_farkas);
}

// On the random instances (barely infeasible ones among them), the verdict with the certificate
// equals the active-set method's alone, and the certificate decides most infeasible ones.
TEST(QpSolver, FarkasVerdictsEqualTheActiveSetMethods) {
  QpWorkspace ws;
  QpOptions active_set_only;
  active_set_only.fast_path = false;
  long infeasible = 0, by_farkas = 0;
  for (long k = 0; k < 10000; ++k) {
    std::mt19937_64 rng(2009 + static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull);
    const Instance in = random_instance(rng, static_cast<int>(rng() % 5));
    const QpResult fast = solve_qp(in.D, in.A, in.b, ws);
    const QpResult slow = solve_qp(in.D, in.A, in.b, ws, active_set_only);
    ASSERT_EQ(fast.status, slow.status) << "instance " << k << " (" << in.kind << ")";
    if (fast.status == QpStatus::Infeasible) ++infeasible;
    by_farkas += fast.infeasible_by_farkas;
    EXPECT_FALSE(slow.infeasible_by_farkas);
  }
  std::cout << by_farkas << " of " << infeasible << " infeasible instances decided by the Farkas certificate\n";
  EXPECT_GT(by_farkas, infeasible / 2);
}

// Counts over a run of random instances.
struct RandomRun {
  long feasible = 0, infeasible = 0, known = 0, compared_ipopt = 0, within_1e6 = 0, ipopt_failed = 0, ipopt_short = 0;
  double worst_kkt = 0.0, worst_obj = 0.0, worst_short = 0.0;
};

// Instances k = first, first + stride, ... below `end` of the seeded sequence (each drawn from its
// own seed, so shards see the same instances as one run): our verdict against GLPK's and against
// the construction, our KKT residual, and IPOPT's objective on feasible instances with independent
// moment rows k % ipopt_every == 0 (IPOPT is not reliable with dependent rows: one reason for
// this solver).
RandomRun check_random_instances(long first, long end, long stride, long ipopt_every) {
  QpWorkspace ws;
  RandomRun run;
  for (long k = first; k < end; k += stride) {
    if (k > first && (k - first) % 100000 < stride)  // a long run says how far it is
      std::cout << "QP instances: " << k << " of " << end << " reached" << std::endl;
    std::mt19937_64 rng(2009 + static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull);
    const Instance in = random_instance(rng, static_cast<int>(rng() % 5));  // the kind drawn too: any stride sees all
    const QpResult r = solve_qp(in.D, in.A, in.b, ws);
    const bool ours = r.status == QpStatus::Optimal;
    EXPECT_GT(r.iterations, -1) << "cycling guard hit at instance " << k;
    if (in.expect_feasible_known) {
      ++run.known;
      EXPECT_EQ(ours, in.expect_feasible) << "instance " << k << " (" << in.kind << ")";
    }
    EXPECT_EQ(ours, glpk_feasible(in.A, in.b)) << "instance " << k << " (" << in.kind << ")";
    if (std::getenv("TRUNKFES_QP_DUMP"))
      std::cout << std::setprecision(17) << "instance " << k << ": status " << static_cast<int>(r.status) << " rank " << r.rank
                << " iterations " << r.iterations << "\nD " << in.D.transpose() << "\nA\n"
                << in.A << "\nb " << in.b.transpose() << "\nu " << r.u.transpose() << "\n";
    if (!ours) {
      ++run.infeasible;
      continue;
    }
    ++run.feasible;
    const double kkt = qp_kkt_residual(in.D, in.A, in.b, r);
    const double scale = std::max(1.0, in.A.cwiseAbs().maxCoeff());
    run.worst_kkt = std::max(run.worst_kkt, kkt / scale);
    EXPECT_LE(kkt, 1e-9 * scale) << "instance " << k << " (" << in.kind << ")";
    if (k % ipopt_every != 0 || r.rank != in.A.rows()) continue;
    const IpoptQpResult ip = solve_qp_ipopt(in.D, in.A, in.b);
    const Eigen::VectorXd& x = ip.u;
    const double obj = ip.objective;
    const bool ipopt_feasible = ip.solved && (in.A * x - in.b).cwiseAbs().maxCoeff() <= 1e-7 * scale && x.minCoeff() >= -1e-12 &&
                                x.maxCoeff() <= 1.0 + 1e-12;
    if (!ipopt_feasible) {
      ++run.ipopt_failed;
      continue;
    }
    ++run.compared_ipopt;
    // Ours is certified optimal by its KKT residual (sufficient for a convex QP), so IPOPT (an
    // interior-point method stopping at its tolerance) can only be as good or worse: never lower.
    // It is within 1e-5 but on rare degenerate instances where it stops short of the optimum at a
    // feasible point (counted, and bounded below); by strong convexity |x - u|^2 <= 2 (f_ipopt -
    // f_ours) / min(D) holds either way.
    const double rel = std::abs(obj - r.objective) / std::max(1e-3, std::abs(obj));
    // Neither point meets the moments exactly: ours is the exact optimum of the moments it meets
    // (b' = A u; its KKT residual is ~1e-13), IPOPT's meets its own within its tolerance. Weak
    // duality with our multipliers bounds how much lower IPOPT's objective can be:
    //   f(x) >= f(u) + lambda'A(x - u) - mu_lower'(-x)+ - mu_upper'(x - 1)+.
    // On an ill-conditioned square system (the moments fix u) that is all the difference there is.
    const double allowance = std::abs(r.lambda.dot(in.A * (x - r.u))) + r.mu_lower.dot((-x).cwiseMax(0.0)) +
                             r.mu_upper.dot((x.array() - 1.0).cwiseMax(0.0).matrix());
    EXPECT_LE(r.objective, obj + allowance + 1e-9 * std::abs(obj) + 1e-12)
        << "instance " << k << ": IPOPT found a lower objective than weak duality allows (by " << r.objective - obj
        << ", allowance " << allowance << ")";
    if (rel > 1e-5 && obj > r.objective) {
      ++run.ipopt_short;
      run.worst_short = std::max(run.worst_short, rel);
    } else {
      run.worst_obj = std::max(run.worst_obj, rel);
      EXPECT_LE(rel, 1e-5) << "instance " << k << " (" << in.kind << "): ipopt " << obj << " ours " << r.objective;
    }
    const double gap = std::max(0.0, obj - r.objective);
    EXPECT_LE((x - r.u).squaredNorm(), 2.0 * gap / in.D.minCoeff() + 1e-10) << "instance " << k;
    run.within_1e6 += rel <= 1e-6;
  }
  EXPECT_LE(run.ipopt_short, std::max(1L, run.compared_ipopt / 1000)) << "IPOPT short of our optimum too often";
  std::ostringstream summary;
  summary << "QP instances " << first << ".." << end << " step " << stride << ": " << run.feasible << " feasible, "
          << run.infeasible << " infeasible (GLPK's verdict compared on all), " << run.known
          << " with a verdict known by construction; " << run.compared_ipopt << " compared with IPOPT (" << run.within_1e6
          << " equal within 1e-6, worst relative difference " << run.worst_obj
          << " on the others, never lower than ours; IPOPT stopped short of ours on " << run.ipopt_short << " (worst "
          << run.worst_short << ") and failed on " << run.ipopt_failed << "); worst scaled KKT residual " << run.worst_kkt
          << "\n";
  std::cout << summary.str();
  // TRUNKFES_QP_SUMMARY: the line also goes to this file (the long test's own record: ctest's
  // LastTest.log is overwritten by the next ctest run in the same build folder).
  if (const char* file = std::getenv("TRUNKFES_QP_SUMMARY")) std::ofstream(file, std::ios::app) << summary.str();
  return run;
}

// 10^4 instances; 2,500 in sanitizer builds, whose task is the memory of every path (feasible,
// infeasible, dependent rows), not the statistics, and where the 10^4 took 74 s of CI's time.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kRandomInstances = 2500;
#else
constexpr long kRandomInstances = 10000;
#endif
TEST(QpSolver, RandomInstancesAgainstGlpkAndIpopt) {
  const RandomRun run = check_random_instances(0, kRandomInstances, 1, 2);
  EXPECT_GT(run.feasible, kRandomInstances * 3 / 10);
  EXPECT_GT(run.infeasible, kRandomInstances / 10);
  EXPECT_GT(run.compared_ipopt, kRandomInstances * 15 / 100);
}

// The long test (ctest label `long`, not in the default run: `ctest -L long`): 10^6
// instances (TRUNKFES_QP_INSTANCES), IPOPT on every feasible one of independent rows, split
// into TRUNKFES_QP_SHARDS processes, this one TRUNKFES_QP_SHARD. TRUNKFES_QP_IPOPT_EVERY=k
// compares IPOPT on every k-th instance only (take k odd, so that both shards get some): the
// verdicts and KKT residuals of all 10^6 then take minutes instead of two hours.
TEST(QpSolverLong, DISABLED_MillionRandomInstancesAgainstGlpkAndIpopt) {
  auto env = [](const char* name, long fallback) {
    const char* v = std::getenv(name);
    return v ? std::atol(v) : fallback;
  };
  // TRUNKFES_QP_FIRST re-runs a stretch (one instance: FIRST=k, INSTANCES=k+1).
  const long n = env("TRUNKFES_QP_INSTANCES", 1000000), shards = env("TRUNKFES_QP_SHARDS", 1),
             shard = env("TRUNKFES_QP_SHARD", 0), first = env("TRUNKFES_QP_FIRST", 0),
             ipopt_every = std::max(1L, env("TRUNKFES_QP_IPOPT_EVERY", 1));
  const RandomRun run = check_random_instances(first + shard, n, shards, ipopt_every);
  if (n - first < 1000) return;  // a re-run stretch: the counts below are for whole runs
  EXPECT_GT(run.feasible, n / shards / 4);
  EXPECT_GT(run.infeasible, n / shards / 10);
  EXPECT_GT(run.compared_ipopt, n / shards / 5 / ipopt_every);
}

}  // namespace
}  // namespace trunkfes
