// Hand-force polytopes: closed forms, GLPK's support LPs as the independent
// solver, the QP's verdict inside and just outside, and the vertical hand load where they meet.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>

#include "glpk_reference.hpp"
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

// Largest violation of the polygon's edges by p (> 0: outside), counter-clockwise vertices.
double polygon_excess(const HandForcePolygon& poly, double x, double y) {
  double worst = -1e300;
  const auto& v = poly.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    const double ex = b[0] - a[0], ey = b[1] - a[1], len = std::hypot(ex, ey);
    worst = std::max(worst, (ey * (x - a[0]) - ex * (y - a[1])) / len);
  }
  return worst;
}

double polytope_excess(const HandForcePolytope& poly, const Vec3& p) {
  double worst = -1e300;
  for (const auto& t : poly.triangles) {
    const Vec3& a = poly.vertices[t[0]];
    const Vec3 n = (poly.vertices[t[1]] - a).cross(poly.vertices[t[2]] - a).normalized();
    worst = std::max(worst, n.dot(p - a));
  }
  return worst;
}

// GLPK: max d'F over { A u + G F = b, 0 <= u <= 1, |F| <= limit }.
double glpk_support(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::VectorXd& b, const Eigen::VectorXd& d) {
  const Eigen::Index n = A.cols(), k = G.cols();
  Eigen::MatrixXd M(A.rows(), n + k);
  M << A, G;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n + k), lo(n + k), hi(n + k);
  c.tail(k) = d;
  lo << Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(k, -kHandForceLimit);
  hi << Eigen::VectorXd::Ones(n), Eigen::VectorXd::Constant(k, kHandForceLimit);
  const test::GlpkLp r = test::glpk_solve_lp(M, b, c, lo, hi);
  EXPECT_EQ(r.status, GLP_OPT);
  return r.objective;
}

bool qp_holds(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  QpWorkspace ws;
  QpResult r;
  solve_qp(Eigen::VectorXd::Ones(A.cols()), A, b, ws, r);
  return r.status == QpStatus::Optimal;
}

TEST(HandForce, BoxesAreExact) {
  // Two DOFs, each moved by a pair of opposed channels: A [0,1]^4 = [-1,1]^2, so with G = I the
  // polygon is the square of half-width 1 about b.
  Eigen::MatrixXd A(2, 4);
  A << 1, -1, 0, 0, 0, 0, 1, -1;
  Eigen::VectorXd b(2);
  b << 0.25, -0.5;
  HandForceWorkspace ws;
  const HandForcePolygon square = sagittal_hand_force_polygon(A, Eigen::MatrixXd::Identity(2, 2), b, ws);
  ASSERT_EQ(square.status, HandForceStatus::Bounded);
  ASSERT_EQ(square.vertices.size(), 4u);
  EXPECT_NEAR(square.area(), 4.0, 1e-9);
  for (const auto& v : square.vertices) {
    EXPECT_NEAR(std::abs(v[0] - b[0]), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(v[1] - b[1]), 1.0, 1e-9);
  }
  // G scaling the second axis by 2 halves that side: a 2 x 1 rectangle.
  Eigen::MatrixXd G2 = Eigen::MatrixXd::Identity(2, 2);
  G2(1, 1) = 2.0;
  EXPECT_NEAR(sagittal_hand_force_polygon(A, G2, b, ws).area(), 2.0, 1e-9);

  // Three DOFs: a cube of 8 vertices, 12 triangles and volume 8 about b.
  Eigen::MatrixXd A3(3, 6);
  A3 << Eigen::MatrixXd::Identity(3, 3), -Eigen::MatrixXd::Identity(3, 3);
  Eigen::VectorXd b3(3);
  b3 << 0.1, 0.2, -0.3;
  const HandForcePolytope cube = hand_force_polytope(A3, Eigen::MatrixXd::Identity(3, 3), b3, ws);
  ASSERT_EQ(cube.status, HandForceStatus::Bounded);
  ASSERT_FALSE(cube.flat);
  EXPECT_EQ(cube.vertices.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_NEAR(cube.volume(), 8.0, 1e-8);
  for (const Vec3& v : cube.vertices) EXPECT_NEAR((v - b3).cwiseAbs().minCoeff(), 1.0, 1e-9);

  // A required moment no channel and no force can give: empty.
  Eigen::MatrixXd Gz = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_EQ(hand_force_polytope(A3, Gz, Eigen::Vector3d(5, 0, 0), ws).status, HandForceStatus::Empty);
  EXPECT_EQ(sagittal_hand_force_polygon(A3, Gz, Eigen::Vector3d(5, 0, 0), ws).status, HandForceStatus::Empty);
  // A force direction no DOF resists: unbounded along it.
  Eigen::MatrixXd Gfree = Eigen::MatrixXd::Identity(3, 3);
  Gfree.col(2).setZero();
  EXPECT_EQ(hand_force_polytope(A3, Gfree, b3, ws).status, HandForceStatus::Unbounded);
}

struct RandomProblem {
  Eigen::MatrixXd A, G;
  Eigen::VectorXd b;
};
RandomProblem random_problem(std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.05, 0.95);
  RandomProblem p;
  p.A = Eigen::MatrixXd::NullaryExpr(4, 8, [&] { return 40.0 * N(rng); });
  p.G = Eigen::MatrixXd::NullaryExpr(4, 3, [&] { return 0.3 * N(rng); });
  Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(8, [&] { return U(rng); });
  p.b = p.A * u;
  return p;
}

TEST(HandForce, VerticesGiveEverySupportGlpkFinds) {
  // The polytope is exact: in any direction its vertices reach as far as the LP over the whole
  // set (GLPK, independently), and no vertex lies beyond it.
  std::mt19937 rng(15);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const RandomProblem p = random_problem(rng);
    HandForceWorkspace ws;
    const HandForcePolygon poly = sagittal_hand_force_polygon(p.A, p.G.leftCols(2), p.b, ws);
    const HandForcePolytope hull = hand_force_polytope(p.A, p.G, p.b, ws);
    ASSERT_EQ(poly.status, HandForceStatus::Bounded);
    ASSERT_EQ(hull.status, HandForceStatus::Bounded);
    ASSERT_FALSE(hull.flat);
    EXPECT_GT(poly.area(), 0.0);
    EXPECT_GT(hull.volume(), 0.0);
    double scale = 0.0;
    for (const Vec3& v : hull.vertices) scale = std::max(scale, v.norm());
    for (int k = 0; k < 20; ++k) {
      Eigen::Vector3d d(N(rng), N(rng), N(rng));
      d.normalize();
      double best = -1e300;
      for (const Vec3& v : hull.vertices) best = std::max(best, d.dot(v));
      EXPECT_NEAR(best, glpk_support(p.A, p.G, p.b, d), 1e-6 * scale) << "trial " << trial;
      const Eigen::Vector2d d2 = Eigen::Vector2d(d[0], d[1]).normalized();
      double best2 = -1e300;
      for (const auto& v : poly.vertices) best2 = std::max(best2, d2[0] * v[0] + d2[1] * v[1]);
      EXPECT_NEAR(best2, glpk_support(p.A, p.G.leftCols(2), p.b, d2), 1e-6 * scale) << "trial " << trial;
    }
  }
}

TEST(HandForce, HoldsWhatTheQpHoldsAndNoMore) {
  // Every force the QP accepts lies in the polygon and polytope, every force it refuses outside
  // (points within 1e-6 of the boundary skipped: there the tolerances decide); along each ray the
  // LP's limit is on the boundary and 1e-4 beyond it the QP refuses.
  std::mt19937 rng(150);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const RandomProblem p = random_problem(rng);
    HandForceWorkspace ws;
    const HandForcePolygon poly = sagittal_hand_force_polygon(p.A, p.G.leftCols(2), p.b, ws);
    const HandForcePolytope hull = hand_force_polytope(p.A, p.G, p.b, ws);
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& v : hull.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const double scale = (hi - lo).maxCoeff();
    for (int k = 0; k < 200; ++k) {
      const Vec3 F = 0.5 * (lo + hi) + 0.6 * (hi - lo).cwiseProduct(Vec3(U(rng), U(rng), U(rng)));
      const bool held = qp_holds(p.A, p.b - p.G * F);
      const double e3 = polytope_excess(hull, F);
      if (std::abs(e3) > 1e-6 * scale) {
        EXPECT_EQ(held, e3 < 0) << "trial " << trial << " excess " << e3;
        (held ? inside : outside)++;
      }
      const Vec3 Fs(F[0], F[1], 0.0);
      const double e2 = polygon_excess(poly, Fs[0], Fs[1]);
      if (std::abs(e2) > 1e-6 * scale) {
        EXPECT_EQ(qp_holds(p.A, p.b - p.G * Fs), e2 < 0) << "trial " << trial;
      }
    }
    HandLoadLp lp;
    for (int k = 0; k < 12; ++k) {
      const double angle = 2.0 * M_PI * k / 12.0;
      const Vec3 d(std::cos(angle), std::sin(angle), 0.0);
      const double t = max_hand_load(p.A, p.G * d, p.b, lp);
      ASSERT_GT(t, 0.0);
      EXPECT_NEAR(polygon_excess(poly, t * d[0], t * d[1]), 0.0, 1e-6 * scale);
      EXPECT_NEAR(polytope_excess(hull, t * d), 0.0, 1e-6 * scale);
      EXPECT_TRUE(qp_holds(p.A, p.b - p.G * (t * d)) || polytope_excess(hull, t * d) > -1e-9 * scale);
      EXPECT_FALSE(qp_holds(p.A, p.b - p.G * ((t + 1e-4 * (1.0 + t)) * d))) << "trial " << trial << " direction " << k;
    }
  }
  EXPECT_GT(inside, 400);
  EXPECT_GT(outside, 3000);
}

// The lowest point where a polygon meets the vertical axis (forward = 0); NaN if it does not.
double lowest_on_vertical_axis(const HandForcePolygon& poly) {
  double low = std::numeric_limits<double>::quiet_NaN();
  const auto& v = poly.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    if ((a[0] <= 0 && b[0] >= 0) || (a[0] >= 0 && b[0] <= 0)) {
      const double y = a[0] == b[0] ? std::min(a[1], b[1]) : a[1] + (b[1] - a[1]) * (0.0 - a[0]) / (b[0] - a[0]);
      if (!(y >= low)) low = y;
    }
  }
  return low;
}

TEST(HandForce, MeetsTheVerticalHandLoadOfTheStudy) {
  // On the reference study's grid (every 5 deg): where the case holds the posture unloaded, the
  // polygon's lowest point on the vertical axis is minus the study's maximum hand load, the lift
  // along the ray is that load, and the unloaded posture (F = 0) lies inside.
  StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  study.pitch = {-25, 55, 5};
  study.roll = {0, 20, 5};
  const Model model = read_osim_file(study.model_path);
  const HandForceStudy hf = run_hand_force(model, study, {1, 8}, 2);
  const StudyResult plain = run_study(model, study, {1, 8}, 2);
  ASSERT_EQ(hf.cases.size(), 2u);
  int held = 0;
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t g = 0; g < hf.cases[c].grid.size(); ++g) {
      const HandForceAtPosture& at = hf.cases[c].grid[g];
      const PostureSolution& s = plain.cases[c].grid[g];
      ASSERT_EQ(at.held_unloaded, s.feasible);
      if (!s.feasible) {
        EXPECT_TRUE(std::isnan(at.directional.lift));
        continue;
      }
      ++held;
      EXPECT_EQ(at.directional.lift, s.max_load);
      ASSERT_EQ(at.sagittal.status, HandForceStatus::Bounded);
      EXPECT_LT(polygon_excess(at.sagittal, 0.0, 0.0), 1e-9);
      EXPECT_NEAR(-lowest_on_vertical_axis(at.sagittal), s.max_load, 1e-6 * (1.0 + s.max_load)) << "grid " << g;
      // Pull and push are where the forward axis leaves the polygon.
      EXPECT_NEAR(polygon_excess(at.sagittal, at.directional.pull, 0.0), 0.0, 1e-6 * (1.0 + at.directional.pull));
      EXPECT_NEAR(polygon_excess(at.sagittal, -at.directional.push, 0.0), 0.0, 1e-6 * (1.0 + at.directional.push));
    }
  EXPECT_GT(held, 40);
  // The 3D polytope at the nominal posture: its slice at right = 0 reaches as the polygon does.
  const HandForcePolytope& nominal = hf.cases[1].polytopes.at(0);
  ASSERT_EQ(nominal.status, HandForceStatus::Bounded);
  const std::size_t g0 = static_cast<std::size_t>(plain.nominal_index);
  EXPECT_NEAR(polytope_excess(nominal, Vec3(0, -plain.cases[1].grid[g0].max_load, 0)), 0.0,
              1e-6 * plain.cases[1].grid[g0].max_load);
  EXPECT_GT(hf.cases[1].grid[g0].directional.push_right, 0.0);
  // The same bytes for any thread count.
  const HandForceStudy one = run_hand_force(model, study, {1, 8}, 1);
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t g = 0; g < one.cases[c].grid.size(); ++g)
      EXPECT_EQ(one.cases[c].grid[g].sagittal.vertices, hf.cases[c].grid[g].sagittal.vertices);
  EXPECT_EQ(one.support_lps, hf.support_lps);
}

}  // namespace
}  // namespace trunkfes
