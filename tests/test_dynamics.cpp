// The seated model in motion on Simbody: its kinematics against the
// project's engine, energy conservation of the conservative system, a static optimum at rest,
// and small oscillations against the linearised stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include <trunkfes/dynamics/seated_dynamics.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study_settings.hpp>

#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct Reference {
  StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  Model model = read_osim_file(study.model_path);
  SeatedSetup setup = make_study_setup(model, study);
  Case c = build_case(model, study, find_case(study, 8));
};
const Reference& reference() {
  static const Reference r;
  return r;
}

// Simbody's bodies sit where the engine's kinematics put them, at random DOF angles.
TEST(Dynamics, SimbodyPosesAreTheEngines) {
  const Reference& r = reference();
  DynamicsSettings settings;
  SeatedDynamics dyn(r.model, r.setup, r.c, settings);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.2, 0.2);
  KinematicsWorkspace kin = make_kinematics_workspace(r.model);
  for (int n = 0; n < 20; ++n) {
    Eigen::VectorXd a(4);
    for (int j = 0; j < 4; ++j) a[j] = angle(rng);
    dyn.start_at(a, Eigen::VectorXd::Zero(4));
    EXPECT_LT((dyn.dof_angle() - a).cwiseAbs().maxCoeff(), 1e-14);
    kin.q = dyn.coordinates();
    compute_kinematics(r.model, kin, KinematicsLevel::Poses);
    const std::vector<Transform> poses = dyn.body_poses();
    int moving = 0;
    for (std::size_t b = 1; b < r.model.bodies.size(); ++b) {
      if (poses[b].R.isIdentity(0.0) && poses[b].p.isZero(0.0)) continue;  // not in Simbody's tree
      ++moving;
      EXPECT_LT((poses[b].R - kin.body_in_ground[b].R).cwiseAbs().maxCoeff(), 1e-12) << r.model.bodies[b].name;
      EXPECT_LT((poses[b].p - kin.body_in_ground[b].p).cwiseAbs().maxCoeff(), 1e-12) << r.model.bodies[b].name;
    }
    EXPECT_EQ(moving, 10);  // pelvis, 5 lumbar vertebrae, thorax, head, 2 arms
  }
}

// Workless couplers, no muscles, no damping: kinetic plus potential energy (gravity from the
// engine's kinematics, the passive springs' closed forms) stays constant as the trunk swings.
TEST(Dynamics, EnergyIsConservedWithoutMusclesAndDamping) {
  const Reference& r = reference();
  for (const Integrator integrator : {Integrator::FixedStep, Integrator::ErrorControlled}) {
    SCOPED_TRACE(integrator == Integrator::FixedStep ? "fixed step" : "error controlled");
    DynamicsSettings settings;
    settings.integrator = integrator;
    settings.coupled_levels = CoupledLevels::Rigid;
    settings.muscles = false;
    settings.accuracy = 1e-9;
    settings.step = 0.002;
    SeatedDynamics dyn(r.model, r.setup, r.c, settings);
    dyn.start_at_posture(15 * kDeg, 4 * kDeg);
    const double e0 = dyn.kinetic_energy() + dyn.potential_energy();
    EXPECT_EQ(dyn.kinetic_energy(), 0.0);
    double most_kinetic = 0, worst = 0;
    for (int step = 0; step < 60; ++step) {
      dyn.advance(0.01, {});
      const double kinetic = dyn.kinetic_energy();
      most_kinetic = std::max(most_kinetic, kinetic);
      worst = std::max(worst, std::abs(kinetic + dyn.potential_energy() - e0));
    }
    EXPECT_GT(most_kinetic, 1.0);  // it falls: joules of motion
    EXPECT_LT(worst, 1e-6 * most_kinetic) << "kinetic up to " << most_kinetic << " J";
  }
}

// The fixed-step reduced-coordinate integration against Simbody's own error-controlled
// integration of the constrained tree: the same motion (a held posture released into a change of
// excitations, the trunk falling and the muscles catching it), within what 4th order predicts:
// halving the step divides the difference by about 16.
TEST(Dynamics, FixedStepFollowsTheErrorControlledReference) {
  const Reference& r = reference();
  SeatedWorkspace ws(r.model);
  const PostureSolution s = solve_posture(r.model, r.setup, r.c, 10 * kDeg, 5 * kDeg, ws, HandLoad::Skip);
  ASSERT_TRUE(s.feasible);
  for (const CoupledLevels levels : {CoupledLevels::Tissue, CoupledLevels::Rigid}) {
    SCOPED_TRACE(levels == CoupledLevels::Tissue ? "tissue" : "rigid");
    const auto run = [&](Integrator integrator, double step) {
      DynamicsSettings settings;
      settings.integrator = integrator;
      settings.coupled_levels = levels;
      settings.dof_damping = 2.0;
      settings.accuracy = 1e-10;
      settings.step = step;
      SeatedDynamics dyn(r.model, r.setup, r.c, settings);
      dyn.start_at_posture(10 * kDeg, 5 * kDeg, s.excitation);
      std::vector<Eigen::VectorXd> path;
      DynamicsInput input;
      for (int k = 0; k < 25; ++k) {
        // The excitations stepped every 20 ms: more extensor, then less.
        input.excitation = s.excitation * (k % 2 ? 1.3 : 0.8);
        dyn.advance(0.02, input);
        path.push_back(dyn.dof_angle());
      }
      return path;
    };
    const auto reference_path = run(Integrator::ErrorControlled, 0.005);
    const auto coarse = run(Integrator::FixedStep, 0.01), fine = run(Integrator::FixedStep, 0.005);
    double coarse_error = 0, fine_error = 0, moved = 0;
    for (std::size_t k = 0; k < reference_path.size(); ++k) {
      coarse_error = std::max(coarse_error, (coarse[k] - reference_path[k]).cwiseAbs().maxCoeff());
      fine_error = std::max(fine_error, (fine[k] - reference_path[k]).cwiseAbs().maxCoeff());
      moved = std::max(moved, (reference_path[k] - reference_path[0]).cwiseAbs().maxCoeff());
    }
    EXPECT_GT(moved, 0.01);  // it moves: more than half a degree
    EXPECT_LT(fine_error, 1e-5 * moved) << "moved " << moved << " rad";
    EXPECT_GT(coarse_error / fine_error, 8.0) << coarse_error << " " << fine_error;
    EXPECT_LT(coarse_error / fine_error, 32.0) << coarse_error << " " << fine_error;
  }
}

// A posture the case holds, with the study's excitations as activations: the DOFs feel no force
// and the trunk stays where it is (the study's statics is the dynamics' equilibrium). Held open
// loop the upright trunk is an unstable equilibrium (an inverted pendulum: see the linearised
// test), so "still" is asked of a short hold at a tight accuracy, where integration errors have
// not yet grown.
TEST(Dynamics, AStaticOptimumStaysStill) {
  const Reference& r = reference();
  for (const auto& [pitch, roll] : {std::pair{10.0, 5.0}, std::pair{30.0, 0.0}, std::pair{-5.0, 12.0}}) {
    SeatedWorkspace ws(r.model);
    const PostureSolution s = solve_posture(r.model, r.setup, r.c, pitch * kDeg, roll * kDeg, ws, HandLoad::Skip);
    ASSERT_TRUE(s.feasible) << pitch << " " << roll;
    DynamicsSettings settings;
    settings.accuracy = 1e-11;
    SeatedDynamics dyn(r.model, r.setup, r.c, settings);
    dyn.start_at_posture(pitch * kDeg, roll * kDeg, s.excitation);
    const Eigen::VectorXd a0 = dyn.dof_angle();
    EXPECT_LT(dyn.dof_force_at(a0).cwiseAbs().maxCoeff(), 1e-6) << pitch << " " << roll;
    DynamicsInput hold;
    hold.excitation = s.excitation;
    for (int step = 0; step < 20; ++step) dyn.advance(0.01, hold);
    EXPECT_LT((dyn.dof_angle() - a0).cwiseAbs().maxCoeff(), 1e-6) << pitch << " " << roll;
  }
}

// Small oscillations about a held posture follow the linearised system M x'' = -K x, with M the
// DOFs' mass matrix (Simbody's, couplers applied) and K = -dF/dx of the DOF forces (the
// engine's, by central differences): started along each mode, the motion is that mode's cos
// (or cosh, where K makes it unstable) to 2 % of how far it moved.
TEST(Dynamics, SmallOscillationsFollowTheLinearisedStiffness) {
  const Reference& r = reference();
  SeatedWorkspace ws(r.model);
  const PostureSolution s = solve_posture(r.model, r.setup, r.c, 10 * kDeg, 5 * kDeg, ws, HandLoad::Skip);
  ASSERT_TRUE(s.feasible);
  DynamicsSettings settings;
  settings.accuracy = 1e-10;
  SeatedDynamics dyn(r.model, r.setup, r.c, settings);
  dyn.start_at_posture(10 * kDeg, 5 * kDeg, s.excitation);
  const Eigen::VectorXd x0 = dyn.dof_angle();
  const Eigen::MatrixXd M = dyn.dof_mass_matrix();
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::MatrixXd K(4, 4);
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    Eigen::VectorXd plus = x0, minus = x0;
    plus[j] += h;
    minus[j] -= h;
    K.col(j) = -(dyn.dof_force_at(plus) - dyn.dof_force_at(minus)) / (2 * h);
  }
  // K is not symmetric (the muscles' moment arms change with the posture at a fixed excitation),
  // so modes may come in complex pairs; x'' = -A x from rest at x0 + u is x0 + cos(sqrt(A) t) u,
  // the matrix function taken through A's (complex) eigenvectors: cos of an imaginary root is
  // the cosh of an unstable mode.
  const Eigen::EigenSolver<Eigen::MatrixXd> modes(M.inverse() * K);
  const Eigen::MatrixXcd V = modes.eigenvectors(), Vinv = V.inverse();
  const Eigen::VectorXcd roots = modes.eigenvalues().cwiseSqrt();
  auto linear_motion = [&](const Eigen::VectorXd& u, double t) {
    Eigen::VectorXcd c(4);
    for (int k = 0; k < 4; ++k) c[k] = std::cos(roots[k] * t);
    return Eigen::VectorXd((V * c.asDiagonal() * Vinv * u.cast<std::complex<double>>()).real());
  };
  for (int m = 0; m < 4; ++m) {
    EXPECT_GT(std::abs(modes.eigenvalues()[m]), 0.1);  // every mode moves within the window
    Eigen::VectorXd v = V.col(m).real();
    if (v.cwiseAbs().maxCoeff() < 1e-3 * V.col(m).cwiseAbs().maxCoeff()) v = V.col(m).imag();
    v /= v.cwiseAbs().maxCoeff();
    // 1e-6 rad: the nonlinear terms (the error at 1e-4 rad is 100 times larger relative to the
    // motion, as they predict) stay far below the linear motion.
    const double amplitude = 1e-6, rate = std::abs(roots[m]);
    // 0.3 s, or a quarter period of a faster oscillation: the unstable modes grow no more than
    // fourfold meanwhile, so what integration errors put into them stays small.
    const double duration = std::min(0.3, 0.5 * M_PI / rate);
    dyn.start_at(x0 + amplitude * v, Eigen::VectorXd::Zero(4), s.excitation);
    DynamicsInput hold;
    hold.excitation = s.excitation;
    double worst = 0, moved = 0;
    for (int k = 1; k <= 10; ++k) {
      dyn.advance(duration / 10, hold);
      const Eigen::VectorXd predicted = amplitude * (linear_motion(v, dyn.time()) - v);  // the change since t = 0
      worst = std::max(worst, (dyn.dof_angle() - x0 - amplitude * v - predicted).cwiseAbs().maxCoeff());
      moved = std::max(moved, predicted.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 0.02 * moved) << "mode " << m << ": lambda " << modes.eigenvalues()[m] << " 1/s^2";
  }
}

// The passive springs' energies are their moments' integrals: -dE/d(angle) is the moment.
TEST(Dynamics, PassiveEnergiesAreTheMomentsIntegrals) {
  const double h = 1e-6;
  for (const HipPassiveMoment& hip : {hip_passive_sci(), hip_passive_non_disabled()})
    for (double a = -0.3; a < 1.8; a += 0.1) {
      const double de = (hip.energy(a + h, 1.1) - hip.energy(a - h, 1.1)) / (2 * h);
      EXPECT_NEAR(-de, hip.moment(a, 1.1), 1e-6 * std::max(1.0, std::abs(hip.moment(a, 1.1)))) << a;
    }
  const LumbosacralPassiveMoment l5 = lumbosacral_passive_default();
  for (const NeutralZoneStiffness* z : {&l5.flexion, &l5.lateral_bend, &l5.axial_twist})
    for (double a = -0.2; a < 0.2; a += 0.0137) {
      const double de = (z->energy(a + h) - z->energy(a - h)) / (2 * h);
      EXPECT_NEAR(-de, z->moment(a), 1e-6 * std::max(1.0, std::abs(z->moment(a)))) << a;
    }
}

// Each equilibrium DOF's passive energy is its passive moment's integral along the DOF angle, at
// random postures of the reference study's model.
TEST(Dynamics, DofPassiveEnergiesAreTheDofMomentsIntegrals) {
  const Reference& r = reference();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-0.35, 0.35);
  std::vector<double> q;
  int nonzero = 0;
  for (int n = 0; n < 30; ++n) {
    apply_posture(r.model, r.setup.configuration, angle(rng), angle(rng), q);
    for (const EquilibriumDof& d : r.setup.dofs) {
      ASSERT_EQ(d.direction.terms.size(), 1u);
      const auto [k, w] = d.direction.terms[0];
      const double h = 1e-6;  // on the DOF angle: the coordinate moves h / w
      std::vector<double> plus = q, minus = q;
      plus[static_cast<std::size_t>(k)] += h / w;
      minus[static_cast<std::size_t>(k)] -= h / w;
      const double de = (dof_passive_energy(r.setup, d, plus) - dof_passive_energy(r.setup, d, minus)) / (2 * h);
      const double moment = dof_passive_moment(r.setup, d, q);
      EXPECT_NEAR(-de, moment, 1e-6 * std::max(1.0, std::abs(moment))) << d.name;
      nonzero += moment != 0.0;
    }
  }
  EXPECT_GT(nonzero, 30);  // the springs were stretched, not all in their neutral zones
}

// A DOF that moves several coordinates together (the toy's pelvic pitch: pelvis tilt against
// hip flexion) is refused, naming it.
TEST(Dynamics, RefusesADofOfSeveralCoordinates) {
  const StudyDefinition study = read_study_string(test::toy_study(), "toy.toml");
  const Model model = read_osim_file(study.model_path);
  const SeatedSetup setup = make_study_setup(model, study);
  const Case c = build_case(model, study, study.cases[0]);
  try {
    SeatedDynamics dyn(model, setup, c, DynamicsSettings{});
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "equilibrium DOF 'pelvic_pitch': the simulation needs each equilibrium DOF to move one free coordinate"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace trunkfes
