// The bounded-variable simplex (solve_lp) against closed-form LPs and against GLPK's simplex on
// random instances built to be degenerate, and the study's maximum hand load against GLPK on
// every posture of every reference case.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <random>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/optimization/lp.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study.hpp>

#include "glpk_reference.hpp"
#include "study_file_runs.hpp"

namespace trunkfes {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

LpResult solve(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c, const Eigen::VectorXd& lower,
               const Eigen::VectorXd& upper) {
  LpWorkspace ws;
  LpResult r;
  solve_lp(M, b, c, lower, upper, ws, r);
  return r;
}

TEST(Lp, ClosedFormVertexInfeasibleAndUnbounded) {
  // max x0 + x1, x0 + 2 x1 = 1.5, x in [0,1]^2: along the row c'x = 0.75 + x0 / 2, so x0 = 1,
  // x1 = 0.25, objective 1.25.
  Eigen::MatrixXd M(1, 2);
  M << 1.0, 2.0;
  const LpResult r =
      solve(M, Eigen::VectorXd::Constant(1, 1.5), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1));
  ASSERT_EQ(r.status, LpStatus::Optimal);
  EXPECT_NEAR(r.x[0], 1.0, 1e-15);
  EXPECT_NEAR(r.x[1], 0.25, 1e-15);
  EXPECT_NEAR(r.objective, 1.25, 1e-15);
  // Beyond the box's reach: x0 + 2 x1 = 3.5 > 3.
  const LpResult no =
      solve(M, Eigen::VectorXd::Constant(1, 3.5), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1));
  EXPECT_EQ(no.status, LpStatus::Infeasible);
  EXPECT_TRUE(std::isnan(no.objective));
  EXPECT_TRUE(std::isnan(no.x[0]));
  // x1 free upwards and in no row: max x1 is unbounded.
  Eigen::MatrixXd Z(1, 2);
  Z << 1.0, 0.0;
  const LpResult up =
      solve(Z, Eigen::VectorXd::Constant(1, 0.5), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 0), Eigen::Vector2d(1, kInf));
  EXPECT_EQ(up.status, LpStatus::Unbounded);
  EXPECT_EQ(up.objective, kInf);
  // The same with a cost that does not reward x1: the optimum is at x1's lower bound.
  const LpResult low =
      solve(Z, Eigen::VectorXd::Constant(1, 0.5), Eigen::Vector2d(0, -1), Eigen::Vector2d(0, 2), Eigen::Vector2d(1, kInf));
  ASSERT_EQ(low.status, LpStatus::Optimal);
  EXPECT_EQ(low.x[0], 0.5);
  EXPECT_EQ(low.x[1], 2.0);
  EXPECT_EQ(low.objective, -2.0);
}

TEST(Lp, BoundFlipsAndFixedVariables) {
  // One row: sum x_j = 2.5 over five [0,1] variables, maximise sum j x_j: the three largest
  // weights fill first (x4 = x3 = 1, x2 = 0.5), reached by bound flips; x0 fixed at 0.
  Eigen::MatrixXd M = Eigen::MatrixXd::Ones(1, 5);
  Eigen::VectorXd c(5), lower = Eigen::VectorXd::Zero(5), upper = Eigen::VectorXd::Ones(5);
  c << 0, 1, 2, 3, 4;
  upper[0] = 0.0;
  const LpResult r = solve(M, Eigen::VectorXd::Constant(1, 2.5), c, lower, upper);
  ASSERT_EQ(r.status, LpStatus::Optimal);
  EXPECT_NEAR(r.objective, 4 + 3 + 0.5 * 2, 1e-14);
  EXPECT_EQ(r.x[0], 0.0);
  EXPECT_NEAR(r.x[2], 0.5, 1e-15);
  EXPECT_EQ(r.x[3], 1.0);
  EXPECT_EQ(r.x[4], 1.0);
}

TEST(Lp, BadInputIsAnErrorNamingWhatIsWrong) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Ones(2, 3);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(2), c = Eigen::VectorXd::Ones(3), lo = Eigen::VectorXd::Zero(3),
                        up = Eigen::VectorXd::Ones(3);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { solve(M, Eigen::VectorXd::Ones(3), c, lo, up); }).find("M is 2 x 3, b has 3 values"),
            std::string::npos);
  Eigen::MatrixXd bad = M;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message([&] { solve(bad, b, c, lo, up); }).find("must be finite"), std::string::npos);
  Eigen::VectorXd lo2 = lo;
  lo2[1] = -kInf;
  EXPECT_NE(message([&] { solve(M, b, c, lo2, up); }).find("variable 1 has bounds"), std::string::npos);
  Eigen::VectorXd up2 = up;
  up2[2] = -1.0;
  EXPECT_NE(message([&] { solve(M, b, c, lo, up2); }).find("variable 2 has bounds"), std::string::npos);
  EXPECT_NE(message([&] {
              solve(Eigen::MatrixXd(2, 0), b, Eigen::VectorXd(0), Eigen::VectorXd(0), Eigen::VectorXd(0));
            }).find("no variables"),
            std::string::npos);
}

// Random LPs of the seated problem's sizes (1-6 rows, 1-40 columns), in five families: dense
// Gaussian rows of moment size; small integers (ties everywhere: degenerate vertices and
// costs); duplicated and zero columns, zero and dependent rows; the maximum-load form (a
// last column free upwards, maximised); general bounds with fixed and unbounded variables.
// The right-hand side is M x0 at a vertex or an interior point x0 (feasible), or random.
struct RandomLp {
  Eigen::MatrixXd M;
  Eigen::VectorXd b, c, lower, upper;
  int family = 0;
};

RandomLp random_lp(std::mt19937_64& rng, int k) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  RandomLp p;
  p.family = k % 5;
  const int m = 1 + static_cast<int>(rng() % 6), n = 1 + static_cast<int>(rng() % 40);
  p.M.resize(m, n);
  p.c.resize(n);
  p.lower = Eigen::VectorXd::Zero(n);
  p.upper = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      p.M(i, j) = p.family == 1 ? static_cast<double>(static_cast<int>(rng() % 5) - 2) : 50.0 * gauss(rng);
  for (int j = 0; j < n; ++j) p.c[j] = p.family == 1 ? static_cast<double>(rng() % 3) : gauss(rng);
  if (p.family == 2) {
    if (n > 1) p.M.col(rng() % n) = p.M.col(rng() % n);
    p.M.col(rng() % n).setZero();
    if (m > 1) p.M.row(rng() % m).setZero();
    if (m > 2) p.M.row(0) = 0.5 * p.M.row(1) - 2.0 * p.M.row(2);
  }
  if (p.family == 3) {
    p.c.setZero();
    p.c[n - 1] = 1.0;
    p.upper[n - 1] = kInf;
    p.M.col(n - 1) *= 0.01;  // a load's moment per newton against muscles' at full force
  }
  if (p.family == 4)
    for (int j = 0; j < n; ++j) {
      p.lower[j] = -uni(rng);
      const int kind = static_cast<int>(rng() % 6);
      p.upper[j] = kind == 0 ? p.lower[j] : kind == 1 ? kInf : p.lower[j] + 2.0 * uni(rng);
    }
  Eigen::VectorXd x0(n);
  const bool vertex = rng() % 2 == 0;
  for (int j = 0; j < n; ++j) {
    const double hi = std::isinf(p.upper[j]) ? p.lower[j] + 3.0 : p.upper[j];
    x0[j] = vertex ? (rng() % 2 ? hi : p.lower[j]) : p.lower[j] + uni(rng) * (hi - p.lower[j]);
  }
  p.b = p.M * x0;
  if (rng() % 6 == 0)
    for (int i = 0; i < m; ++i) p.b[i] = 50.0 * std::sqrt(static_cast<double>(n)) * gauss(rng);
  return p;
}

LpStatus glpk_status(const test::GlpkLp& g) {
  if (g.status == GLP_OPT) return LpStatus::Optimal;
  if (g.status == GLP_UNBND) return LpStatus::Unbounded;
  return LpStatus::Infeasible;
}

TEST(Lp, AgreesWithGlpkOnRandomDegenerateInstances) {
  std::mt19937_64 rng(20261218);
  LpWorkspace ws;  // one workspace across sizes, as a thread's would be
  LpResult r;
  int counts[3] = {0, 0, 0};
  double worst_objective = 0.0, worst_residual = 0.0;
  long iterations = 0;
  // TRUNKFES_LP_INSTANCES=N runs N instead (a longer check by hand; the issue-12 note reports 10^6).
  const char* env = std::getenv("TRUNKFES_LP_INSTANCES");
  const int kInstances = env ? std::atoi(env) : 20000;
  for (int k = 0; k < kInstances; ++k) {
    const RandomLp p = random_lp(rng, k);
    solve_lp(p.M, p.b, p.c, p.lower, p.upper, ws, r);
    const test::GlpkLp g = test::glpk_solve_lp(p.M, p.b, p.c, p.lower, p.upper);
    ASSERT_EQ(r.status, glpk_status(g)) << "instance " << k << " family " << p.family << " (GLPK status " << g.status << ")";
    ++counts[static_cast<int>(r.status)];
    iterations += r.iterations;
    if (r.status != LpStatus::Optimal) continue;
    // Ours is a point of the feasible set (bounds exactly, rows to rounding) ...
    const double scale = 1.0 + p.b.lpNorm<Eigen::Infinity>() + p.M.cwiseAbs().maxCoeff() * r.x.cwiseAbs().sum();
    for (Eigen::Index j = 0; j < r.x.size(); ++j) {
      ASSERT_GE(r.x[j], p.lower[j]);
      ASSERT_LE(r.x[j], p.upper[j]);
    }
    const double residual = (p.M * r.x - p.b).lpNorm<Eigen::Infinity>() / scale;
    worst_residual = std::max(worst_residual, residual);
    EXPECT_LE(residual, 1e-9) << "instance " << k;  // the feasibility tolerance (measured worst over 10^6: 1.1e-12)
    EXPECT_DOUBLE_EQ(r.objective, p.c.dot(r.x));
    // ... with GLPK's optimal value, within the solvers' 1e-9 tolerances on bounds and reduced
    // costs (measured worst: 4.4e-13 over these 20,000; 4.9e-11 over 10^6).
    const double gap = std::abs(r.objective - g.objective) / (1.0 + std::abs(g.objective) + p.c.cwiseAbs().maxCoeff());
    worst_objective = std::max(worst_objective, gap);
    EXPECT_LE(gap, 1e-9) << "instance " << k << " family " << p.family << ": ours " << r.objective << ", GLPK " << g.objective;
  }
  std::cout << "[ lp ] " << kInstances << " instances: " << counts[0] << " optimal, " << counts[1] << " infeasible, " << counts[2]
            << " unbounded; mean " << static_cast<double>(iterations) / kInstances << " iterations; worst relative objective gap "
            << worst_objective << ", worst relative row residual " << worst_residual << "\n";
  EXPECT_GE(kInstances, 1000);
  EXPECT_GT(counts[0], kInstances / 2);
  EXPECT_GT(counts[1], kInstances / 50);
  EXPECT_GT(counts[2], 10);
}

// The anti-cycling and refactorization paths, forced: Bland's rule from the first pivot, and a
// fresh basis inverse after every pivot, on the same families (GLPK's optimum again).
TEST(Lp, BlandsRuleAndEveryPivotRefactorizedAgreeWithGlpk) {
  LpOptions bland, refactor;
  bland.degenerate_before_bland = 0;
  refactor.refactor_every = 1;
  for (const LpOptions* options : {&bland, &refactor}) {
    std::mt19937_64 rng(99);
    LpWorkspace ws;
    LpResult r;
    for (int k = 0; k < 3000; ++k) {
      const RandomLp p = random_lp(rng, k);
      solve_lp(p.M, p.b, p.c, p.lower, p.upper, ws, r, *options);
      const test::GlpkLp g = test::glpk_solve_lp(p.M, p.b, p.c, p.lower, p.upper);
      ASSERT_EQ(r.status, glpk_status(g)) << "instance " << k << (options == &bland ? " (Bland)" : " (refactorized)");
      if (r.status != LpStatus::Optimal) continue;
      EXPECT_LE(std::abs(r.objective - g.objective) / (1.0 + std::abs(g.objective) + p.c.cwiseAbs().maxCoeff()), 1e-9)
          << "instance " << k;
    }
  }
}

TEST(Lp, SameBitsFromAReusedWorkspace) {
  std::mt19937_64 rng(7);
  const RandomLp p = random_lp(rng, 0), q = random_lp(rng, 3);
  LpWorkspace ws;
  LpResult a, b, c;
  solve_lp(p.M, p.b, p.c, p.lower, p.upper, ws, a);
  solve_lp(q.M, q.b, q.c, q.lower, q.upper, ws, b);  // another size in between
  solve_lp(p.M, p.b, p.c, p.lower, p.upper, ws, c);
  ASSERT_EQ(a.status, c.status);
  EXPECT_EQ(a.iterations, c.iterations);
  for (Eigen::Index j = 0; j < a.x.size(); ++j)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.x[j]), std::bit_cast<std::uint64_t>(c.x[j]));
}

// The study's maximum hand load on every grid posture of every reference case
// where the case holds the posture: the same LP solved by GLPK gives the same load. On the
// built-in model and on the 318-fascicle lumbar model (where ../shared has it).
class MaxHandLoad : public ::testing::TestWithParam<const char*> {};

TEST_P(MaxHandLoad, MatchesGlpkOnEveryPostureOfEveryReferenceCase) {
  const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/" + GetParam());
  if (!std::filesystem::exists(study.model_path)) GTEST_SKIP() << study.model_path << " not found (../shared is absent): skipped";
  const Model model = read_osim_file(study.model_path);
  const SeatedSetup setup = make_study_setup(model, study);
  SeatedWorkspace ws(model);
  PostureSolution sol;
  int compared = 0;
  double worst = 0.0;
  const std::vector<double> pitches = study.pitch.values_deg(), rolls = study.roll.values_deg();
  std::vector<Case> cases;
  for (const CaseDefinition& d : study.cases) cases.push_back(build_case(model, study, d));
  for (double pitch : pitches)
    for (double roll : rolls) {
      evaluate_seated_posture(model, setup, pitch * kDeg, roll * kDeg, ws, sol);
      for (const Case& c : cases) {
        solve_evaluated_posture(model, setup, c, ws, sol, HandLoad::Maximize);
        if (!sol.feasible || ws.channel_qp.used.empty()) continue;
        const Eigen::MatrixXd& A = ws.channel_qp.A;
        const Eigen::VectorXd g = seated_hand_load_moment(model, setup, ws.pose.kin);
        const auto n = A.cols();
        Eigen::MatrixXd M(A.rows(), n + 1);
        M << A, g;
        Eigen::VectorXd cost = Eigen::VectorXd::Zero(n + 1), lower = Eigen::VectorXd::Zero(n + 1),
                        upper = Eigen::VectorXd::Ones(n + 1);
        cost[n] = 1.0;
        upper[n] = kInf;
        const test::GlpkLp ref = test::glpk_solve_lp(M, sol.required_moment, cost, lower, upper);
        ASSERT_EQ(ref.status == GLP_UNBND, sol.max_load_unbounded) << "case " << c.id << " at " << pitch << ", " << roll;
        if (sol.max_load_unbounded) continue;
        ASSERT_EQ(ref.status, GLP_OPT) << "case " << c.id << " at " << pitch << ", " << roll;
        const double gap = std::abs(sol.max_load - ref.objective) / (1.0 + ref.objective);
        worst = std::max(worst, gap);
        EXPECT_LE(gap, 1e-11) << "case " << c.id << " at pitch " << pitch << ", roll " << roll << ": " << sol.max_load
                              << " N, GLPK " << ref.objective << " N";
        ++compared;
      }
    }
  std::cout << "[ load ] " << compared << " feasible case postures compared with GLPK; worst relative gap " << worst << "\n";
  EXPECT_GT(compared, 10000);
}

INSTANTIATE_TEST_SUITE_P(Studies, MaxHandLoad, ::testing::Values("reference.toml", "lumbar_fascicles.toml"),
                         [](const auto& info) { return std::string(info.param).substr(0, std::string(info.param).find('.')); });

}  // namespace
}  // namespace trunkfes
