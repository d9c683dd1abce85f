// Seated statics on the reference study file: equilibrium, channel tying,
// symmetry, the exact maximum load against 1 N stepping, and study-file errors.
#include <gtest/gtest.h>

#include <barrier>
#include <thread>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct Fixture {
  StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  Model model = read_osim_file(study.model_path);
  SeatedSetup setup = make_study_setup(model, study);
  Case case_of(int id) const { return build_case(model, study, find_case(study, id)); }
};

const Fixture& fx() {
  static const Fixture f;
  return f;
}

// No answer for a posture the model does not cover: non-finite
// angles or angles whose mapping leaves a coordinate's range are errors that
// name the coordinate and its range, for one posture and, before any solve,
// for a study grid.
TEST(PostureRange, OutOfRangeOrNonFinitePosturesAreErrors) {
  const auto& f = fx();
  SeatedWorkspace ws(f.model);
  const Case c8 = f.case_of(8);
  auto message = [&](double pitch, double roll) {
    try {
      solve_posture(f.model, f.setup, c8, pitch, roll, ws);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(1e10 * kDeg, 0.0).find("coordinate 'pelvic_pitch' at 3.10559e+09 deg, outside its range -45 to 45 deg"),
            std::string::npos)
      << message(1e10 * kDeg, 0.0);
  EXPECT_NE(message(std::nan(""), 0.0).find("must be finite"), std::string::npos);
  EXPECT_NE(message(0.0, std::numeric_limits<double>::infinity()).find("must be finite"), std::string::npos);
  EXPECT_EQ(message(55 * kDeg, 20 * kDeg), "");  // the grid's corner is inside
  EXPECT_EQ(posture_range_error(f.model, f.setup.configuration, 55 * kDeg, 20 * kDeg), "");
  // Grids the study cannot answer for are refused before any posture is solved.
  auto refusal = [&](const StudyDefinition& study) {
    try {
      run_study(f.model, study, {1}, 1);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(it ran)");
  };
  StudyDefinition wide = f.study;  // to 180 deg of flexion
  wide.pitch.to_deg = 180;
  const std::string what = refusal(wide);
  EXPECT_NE(what.find("reference.toml: the posture grid leaves the model: trunk pitch"), std::string::npos) << what;
  EXPECT_NE(what.find("outside its range"), std::string::npos) << what;
  // The time estimate, which solves sample postures before the run, refuses them alike (its error
  // named no file). Its samples include the grid's last posture, pitch 180 deg.
  try {
    measure_seconds_per_posture(f.model, plan_study(f.model, wide, {1}));
    ADD_FAILURE() << "a grid leaving the model was timed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reference.toml: the posture grid leaves the model: trunk pitch"), std::string::npos)
        << e.what();
  }
  // Without (0, 0) "at nominal" would be another posture's answer (it said nominal_feasible = yes).
  StudyDefinition shifted = f.study;
  shifted.pitch.from_deg = 0.5;
  EXPECT_NE(refusal(shifted).find("does not contain the nominal posture (pitch 0, roll 0)"), std::string::npos)
      << refusal(shifted);
}

// The invariant every feasible answer meets before it is reported: bounds
// and moment equalities (a violation is an error, not a result).
TEST(FeasibleSolution, InvariantCatchesWhatASolverCouldGetWrong) {
  Eigen::MatrixXd A(2, 3);
  A << 10, -5, 0, 0, 4, 8;
  const Eigen::VectorXd u = (Eigen::VectorXd(3) << 0.5, 0.2, 0.25).finished();
  const Eigen::VectorXd b = A * u;
  EXPECT_EQ(feasible_solution_error(A, u, b), "");
  Eigen::VectorXd over = u;
  over[1] = 1.01;
  EXPECT_NE(feasible_solution_error(A, over, A * over).find("excitation 1.01 on channel 1"), std::string::npos);
  Eigen::VectorXd nan = u;
  nan[2] = std::nan("");
  EXPECT_NE(feasible_solution_error(A, nan, b).find("must be finite, in [0, 1]"), std::string::npos);
  Eigen::VectorXd off = b;
  off[1] += 1e-3;
  EXPECT_NE(feasible_solution_error(A, u, off).find("misses the moment about DOF 1 by -0.001"), std::string::npos)
      << feasible_solution_error(A, u, off);
  off[1] = b[1] + 0.5e-6;  // within 1e-6 x max(1, |b|)
  EXPECT_EQ(feasible_solution_error(A, u, off), "");
  // Every feasible posture of the reference study's case 8 passes it (solve_posture would throw).
  SeatedWorkspace ws(fx().model);
  int feasible = 0;
  for (double p = -25; p <= 55; p += 10)
    for (double r = 0; r <= 20; r += 10)
      feasible += solve_posture(fx().model, fx().setup, fx().case_of(8), p * kDeg, r * kDeg, ws).feasible;
  EXPECT_GT(feasible, 10);
  // A case with no channel: nothing can pull, so a posture asking active moments is not held (it used to crash).
  Case none;
  none.id = 99;
  const PostureSolution s = solve_posture(fx().model, fx().setup, none, 20 * kDeg, 0.0, ws);
  EXPECT_GT(s.required_moment.lpNorm<Eigen::Infinity>(), 1.0);
  EXPECT_FALSE(s.feasible);
  EXPECT_EQ(s.excitation.size(), 0);
  EXPECT_EQ(s.max_load, 0.0);
}

TEST(StudyFile, GridAxisValuesAndLimits) {
  EXPECT_EQ((GridAxis{-1, 1, 0.5}.values_deg()), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  EXPECT_TRUE((GridAxis{1, 0, 1}.values_deg()).empty());
  EXPECT_EQ((GridAxis{0, 100000, 1}.values_deg()).size(), 100001u);
  EXPECT_THROW((GridAxis{0, 1e300, 1e-300}.values_deg()), InputError);  // once undefined (lround overflow)
  EXPECT_THROW((GridAxis{0, 1, 0}.values_deg()), InputError);
  EXPECT_THROW((GridAxis{std::nan(""), 1, 1}.values_deg()), InputError);
}

TEST(StudyFile, ReferenceStudyHasTheSpecCases) {
  const auto& s = fx().study;
  EXPECT_EQ(s.cases.size(), 29u);
  EXPECT_EQ(s.pitch.values_deg().size(), 81u);
  EXPECT_EQ(s.roll.values_deg().size(), 21u);
  EXPECT_DOUBLE_EQ(s.subject.stimulated_force_factor, 0.5);
  EXPECT_EQ(s.excitation_map_cases, (std::vector<int>{8, 12}));
  EXPECT_TRUE(s.figures);
  const std::size_t per_side[30] = {0, 18, 15, 13, 12, 10, 4, 4, 4, 4, 4, 4, 4, 4, 4,
                                    4, 4,  4,  4,  4,  4,  4, 4, 3, 5, 5, 5, 5, 5, 5};
  for (const auto& c : s.cases) EXPECT_EQ(c.channels.size(), per_side[c.id]) << "case " << c.id;
  const Case c1 = fx().case_of(1);
  EXPECT_EQ(c1.channels.size(), 36u);  // left and right are separate channels
  EXPECT_EQ(fx().setup.coupled_levels.size(), 5u);
}

// Sum of r F over the case's muscles equals the required active moment at each DOF.
TEST(SeatedStatics, EquilibriumTyingAndSymmetry) {
  SeatedWorkspace ws(fx().model);
  const Case c = fx().case_of(1);
  int feasible = 0;
  for (double pitch : {-20.0, 0.0, 15.0, 30.0})
    for (double roll : {0.0, 5.0}) {
      const PostureSolution s = solve_posture(fx().model, fx().setup, c, pitch * kDeg, roll * kDeg, ws, HandLoad::Skip);
      if (!s.feasible) continue;
      ++feasible;
      for (int j = 0; j < 4; ++j) {
        double M = 0;
        for (Eigen::Index i = 0; i < s.force.size(); ++i)
          for (const auto& [k, w] : fx().setup.dofs[j].direction.terms) M += w * ws.pose.geometry.moment_arm(i, k) * s.force[i];
        EXPECT_NEAR(M, s.required_moment[j], 1e-8 * std::max(1.0, std::abs(s.required_moment[j])))
            << pitch << " " << roll << " dof " << j;
      }
      EXPECT_GE(s.excitation.minCoeff(), 0.0);
      EXPECT_LE(s.excitation.maxCoeff(), 1.0);
      if (roll == 0.0) {  // symmetric posture, symmetric model: equal left and right excitations
        for (std::size_t k = 0; k < c.channels.size() / 2; ++k) {
          EXPECT_NEAR(s.excitation[static_cast<Eigen::Index>(k)],
                      s.excitation[static_cast<Eigen::Index>(k + c.channels.size() / 2)], 1e-7)
              << c.channels[k].name;
        }
      }
    }
  EXPECT_GE(feasible, 6);
  // Tied segments share one excitation: their forces are that excitation times their strength.
  const Case c2 = fx().case_of(2);
  const PostureSolution s2 = solve_posture(fx().model, fx().setup, c2, 10 * kDeg, 0.0, ws, HandLoad::Skip);
  ASSERT_TRUE(s2.feasible);
  for (std::size_t k = 0; k < c2.channels.size(); ++k)
    for (int i : c2.channels[k].muscles) {
      const double fmax = 0.5 * musculotendon_state(fx().model.muscles[i], ws.pose.geometry.length[i]).max_active_force;
      EXPECT_NEAR(s2.force[i], s2.excitation[static_cast<Eigen::Index>(k)] * fmax, 1e-9);
    }
  // Muscles outside a case stay silent.
  const Case c23 = fx().case_of(23);
  const PostureSolution s23 = solve_posture(fx().model, fx().setup, c23, 0.0, 0.0, ws, HandLoad::Skip);
  ASSERT_TRUE(s23.feasible);
  for (const char* n : {"RA_r", "EO_l", "QL_r", "LD1_r", "AM_l", "SM_r"})
    EXPECT_EQ(s23.force[fx().model.find_muscle(n)], 0.0) << n;
}

// The exact maximum load floored to 1 N equals the last load that 1 N stepping finds feasible.
// A PostureSolution reused from solve to solve (as a front-end looping over postures would) holds
// exactly what a fresh one does: nothing of the earlier solve survives, feasible or not.
// DOFs are found by their role, not by their place in the study file.
TEST(SeatedStatics, EquilibriumDofsFoundByPassiveModel) {
  const SeatedSetup& s = fx().setup;
  for (const PassiveModel p : {PassiveModel::Hip, PassiveModel::LumbosacralFlexion, PassiveModel::LumbosacralLateralBend,
                               PassiveModel::LumbosacralAxialTwist}) {
    const int j = equilibrium_dof_index(fx().model, s, p);
    ASSERT_GE(j, 0);
    EXPECT_EQ(s.dofs[static_cast<std::size_t>(j)].passive, p);
  }
  SeatedSetup reordered = s;
  std::swap(reordered.dofs[0], reordered.dofs[1]);
  EXPECT_EQ(equilibrium_dof_index(fx().model, reordered, PassiveModel::Hip),
            equilibrium_dof_index(fx().model, s, PassiveModel::LumbosacralFlexion));
  SeatedSetup none = s;
  none.dofs.clear();
  EXPECT_THROW(equilibrium_dof_index(fx().model, none, PassiveModel::Hip), InputError);
}

TEST(SeatedStatics, ReusedSolutionKeepsNothingOfTheLastSolve) {
  SeatedWorkspace ws(fx().model), fresh_ws(fx().model);
  PostureSolution reused;
  int infeasible = 0, feasible = 0;
  for (int id : {1, 8, 12})
    for (double pitch : {0.0, 50.0, -20.0, 10.0, 55.0}) {
      const Case c = fx().case_of(id);
      evaluate_seated_posture(fx().model, fx().setup, pitch * kDeg, 5 * kDeg, ws, reused);
      solve_evaluated_posture(fx().model, fx().setup, c, ws, reused);
      const PostureSolution fresh = solve_posture(fx().model, fx().setup, c, pitch * kDeg, 5 * kDeg, fresh_ws);
      ASSERT_EQ(reused.feasible, fresh.feasible) << id << " " << pitch;
      (fresh.feasible ? feasible : infeasible)++;
      EXPECT_EQ(reused.objective, fresh.objective);
      EXPECT_EQ(reused.at_upper_bound, fresh.at_upper_bound);
      EXPECT_EQ(reused.at_lower_bound, fresh.at_lower_bound);
      EXPECT_EQ(reused.max_load, fresh.max_load);
      EXPECT_EQ(reused.excitation, fresh.excitation);
      EXPECT_EQ(reused.force, fresh.force);
      if (fresh.feasible) {
        EXPECT_EQ(reused.constraint_moment, fresh.constraint_moment);
      }
    }
  EXPECT_GT(feasible, 0);
  EXPECT_GT(infeasible, 0);
}

TEST(SeatedStatics, MaximumLoadMatchesOneNewtonStepping) {
  SeatedWorkspace ws(fx().model);
  int compared = 0;
  for (int id : {1, 8, 12})
    for (double pitch : {-10.0, 0.0, 20.0}) {
      const Case c = fx().case_of(id);
      const PostureSolution s = solve_posture(fx().model, fx().setup, c, pitch * kDeg, 0.0, ws, HandLoad::Maximize);
      if (!s.feasible || s.max_load_unbounded) continue;
      // Step: the load's moment per newton, from the generalized force of the hand points (the
      // load pulls along gravity as the tilted seat sees it, half on each hand).
      Eigen::Vector4d g = Eigen::Vector4d::Zero();
      ASSERT_EQ(fx().setup.hand_points.size(), 2u);
      const Vec3 half_newton = 0.5 * nominal_seat_gravity(fx().model, fx().setup).normalized();
      for (const auto& h : fx().setup.hand_points) {
        const Vec3 x = ws.pose.kin.body_in_ground[h.body].apply(h.point);
        const Eigen::VectorXd Q = point_force_generalized_force(fx().model, ws.pose.kin, h.body, x, half_newton);
        for (int j = 0; j < 4; ++j)
          for (const auto& [k, w] : fx().setup.dofs[j].direction.terms) g[j] += w * Q[k];
      }
      // The same channel QP solve_posture solved, built again at the posture evaluated.
      ChannelQp cq;
      build_channel_qp(c, ws.capacity, cq);
      const Eigen::MatrixXd& A = cq.A;
      const Eigen::VectorXd& D = cq.D;
      QpWorkspace qw;
      int last = -1;
      for (int L = 0; L < 2000; ++L) {
        if (solve_qp(D, A, s.required_moment - L * g, qw).status != QpStatus::Optimal) break;
        last = L;
      }
      EXPECT_EQ(last, static_cast<int>(std::floor(s.max_load + 1e-9)))
          << "case " << id << " pitch " << pitch << " exact " << s.max_load;
      ++compared;
    }
  EXPECT_GE(compared, 5);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << text;
  return p.string();
}

std::string reference_text() { return test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml"); }

using BadStudy = test::BadEdit;
class StudyFileErrors : public ::testing::TestWithParam<BadStudy> {};

TEST_P(StudyFileErrors, NameKeyAndLine) {
  std::string text = reference_text();
  const auto pos = text.find(GetParam().from);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, std::string(GetParam().from).size(), GetParam().to);
  const std::string path = write_temp("bad_study", text);
  try {
    read_study_file(path);
    FAIL() << "no error";
  } catch (const StudyFileError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, StudyFileErrors,
    ::testing::Values(
        BadStudy{"stimulated_force_factor = 0.5", "stimulated_force_factr = 0.5", "subject.stimulated_force_factr: unknown key"},
        BadStudy{"pitch_deg = { from = -25, to = 55, step = 1 }", "pitch_deg = { from = 55, to = -25, step = 1 }",
                 "grid would be empty"},
        BadStudy{"roll_deg = { from = 0, to = 20, step = 1 }", "roll_deg = { from = 0, to = 20, step = 0 }",
                 "grid.roll_deg.step: must be positive"},
        BadStudy{"channels = [[\"ES\"], [\"EO\", \"IO\"], [\"G1\", \"G2\", \"G3\"], [\"IL\", \"PM\"]]",
                 "channels = [[\"ES\"], [\"EO\", \"IOO\"], [\"G1\", \"G2\", \"G3\"], [\"IL\", \"PM\"]]", "unknown segment 'IOO'"},
        BadStudy{"hip_passive = \"sci\"", "hip_passive = \"paraplegic\"", "unknown hip passive moment model"},
        BadStudy{"[grid]", "[grid\n", "not valid TOML"}, BadStudy{"id = 2\n", "id = 1\n", "duplicate case id 1"},
        BadStudy{"excitation_maps = [8, 12]", "excitation_maps = [8, 99]", "outputs.excitation_maps: not a case id"},
        BadStudy{"figures = true", "figures = 3", "outputs.figures: expected true or false"},
        BadStudy{"seat_body = \"ground\"", "seat_bdy = \"ground\"", "seated.seat_bdy: unknown key"},
        BadStudy{"others = \"default\"", "others = \"neutral\"", "seated.others: expected \"default\" or \"zero\""},
        BadStudy{"pelvic_pitch = { sum = { pelvic_pitch = 1 } }", "", "seated.pelvic_pitch: missing"},
        BadStudy{"pelvic_pitch = { sum = { pelvic_pitch = 1 } }", "pelvic_pitch = { sum = { pelvic_pitch = \"one\" } }",
                 "seated.pelvic_pitch.sum.pelvic_pitch: expected a finite number"},
        BadStudy{"passive = \"lumbosacral_flexion\"", "passive = \"lumbar\"", "unknown passive model 'lumbar'"},
        BadStudy{"hip_flexion = { femur_angle_r = 1, pelvic_pitch = 1 }", "",
                 "hip_flexion: the hip passive model needs the hip flexion angle"},
        BadStudy{"name = \"L5S1_lateral_bend\"", "name = \"L5S1_flexion\"", "duplicate equilibrium DOF name"},
        BadStudy{"name = \"reference\"", "name = \"reference\"\ncriterion = \"cubic\"",
                 "study.criterion: unknown criterion 'cubic' (expected sum_of_squares, sum_of_cubes or min_max)"},
        BadStudy{"compare_criteria = [\"sum_of_cubes\", \"min_max\"]", "compare_criteria = [\"min_max\", \"min_max\"]",
                 "outputs.compare_criteria: a criterion listed twice"},
        BadStudy{"compare_criteria = [\"sum_of_cubes\", \"min_max\"]", "compare_criteria = [\"minmax\"]",
                 "outputs.compare_criteria: unknown criterion 'minmax'"},
        BadStudy{"hand_force = [1, 8]", "hand_force = [1, 30]", "outputs.hand_force: not a case id"},
        BadStudy{"hand_force_postures = [[0, 0], [30, 0], [0, 15]]", "hand_force_postures = [[0, 0], [30]]",
                 "outputs.hand_force_postures: expected an array of [trunk pitch, trunk roll] pairs (deg)"},
        BadStudy{"hand_force_postures = [[0, 0], [30, 0], [0, 15]]", "hand_force_postures = [[0, nan]]",
                 "outputs.hand_force_postures: posture angles must be finite numbers (deg)"},
        BadStudy{"kind = \"strength\"", "kind = \"stiffness\"", "robustness.parameter 1.kind: unknown kind 'stiffness'"},
        BadStudy{"range = [0.26, 0.50]", "range = [0.50, 0.26]",
                 "robustness.parameter 1.range: expected [low, high], finite numbers with low <= high"},
        BadStudy{"range = [0.26, 0.50]", "range = [0.26, 1.5]", "robustness.parameter 1.range: a strength is a share of Fmax"},
        BadStudy{"range = [0.9, 1.1]\n\n[[robustness.parameter]]\nname = \"trunk mass\"",
                 "range = [0.9, 1.1]\nper = \"segment\"\n\n[[robustness.parameter]]\nname = \"trunk mass\"",
                 "robustness.parameter 2.per: expected body or all"},
        BadStudy{"samples = 1000", "samples = 0", "robustness.samples: expected a whole number from 1 to 10000000"},
        BadStudy{"probability = 0.9 ", "probability = 1.5 ", "robustness.probability: expected 0 < p <= 1"},
        BadStudy{"cases = [8]\nprobability", "cases = [99]\nprobability", "robustness.cases: not a case id"},
        BadStudy{"shape = \"linear\"", "shape = \"sigmoid\"", "controller.shape: expected linear or smooth"},
        BadStudy{"saturation_us = 200", "saturation_us = 10", "controller: expected 0 <= threshold_us < saturation_us"},
        BadStudy{"threshold_us = 20", "threshold_us = 20\ngain = 2", "controller.gain: unknown key"},
        BadStudy{"saturation_us = 200", "saturation_us = 200\n[[controller.channel]]\nname = \"ES_x\"",
                 "controller.channel 1.name: 'ES_x' is no channel of the cases"},
        BadStudy{"saturation_us = 200",
                 "saturation_us = 200\n[[controller.channel]]\nname = \"ES_r\"\n[[controller.channel]]\nname = \"ES_r\"",
                 "controller.channel 2.name: channel 'ES_r' is listed twice"},
        BadStudy{"saturation_us = 200", "saturation_us = 200\n[[controller.channel]]\nname = \"EO+IO_l\"\nthreshold_us = 300",
                 "controller.channel 1: expected 0 <= threshold_us < saturation_us"},
        BadStudy{"pitch_frequency_hz = 2.0", "pitch_frequency_hz = -1",
                 "simulation.pitch_frequency_hz: expected 0 <= value <= 100"},
        BadStudy{"controller_rate_hz = 50", "controller_rate_hz = 0",
                 "simulation.controller_rate_hz: expected 0 < value <= 10000"},
        BadStudy{"fall_limit_deg = 30", "fall_limit_deg = 30\nintegral_gain = 1", "simulation.integral_gain: unknown key"},
        BadStudy{"objective = \"feasible\"", "objective = { weights = { feasible = 1e308, flexion = 1 } }",
                 "select.objective.weights: a weight is a number from 0 to 1e12 (only their ratios matter)"},
        BadStudy{"name = \"reference\"", "name = \"ref\\nerence\"",
                 "study.name: must not contain control characters (a newline or tab would break file headers)"},
        BadStudy{"stimulated_force_factor = 0.5", "stimulated_force_factor = 0.5\nstrength = \"strong\"",
                 "subject.strength: unknown strength profile 'strong' (expected \"seed\" or \"literature\")"},
        BadStudy{"setting = \"seated_pelvic_tilt_deg\"", "setting = \"pelvic_tilt\"",
                 "calibration.unknown 1.setting: expected one of seated_pelvic_tilt_deg"},
        BadStudy{"from = -10\nto = 30", "from = 30\nto = -10", "calibration.unknown 1: expected from <= to"},
        BadStudy{"{ case = 8, quantity = \"flexion_deg\", value = 49, tolerance = 5 }",
                 "{ case = 88, quantity = \"flexion_deg\", value = 49, tolerance = 5 }",
                 "calibration.targets 4.case: the study has no case 88"},
        BadStudy{"{ case = 8, quantity = \"flexion_deg\", value = 49, tolerance = 5 }",
                 "{ case = 8, quantity = \"flexion\", value = 49, tolerance = 5 }",
                 "calibration.targets 4.quantity: expected flexion_deg, extension_deg"},
        BadStudy{"{ case = 8, quantity = \"flexion_deg\", value = 49, tolerance = 5 }",
                 "{ case = 8, quantity = \"flexion_deg\", value = 49, tolerance = 0 }",
                 "calibration.targets 4.tolerance: must be > 0"},
        BadStudy{"confirm = { femur_angle_deg = 5,", "confirm = { seated_pelvic_tilt_deg = 5, femur_angle_deg = 5,",
                 "calibration.confirm.seated_pelvic_tilt_deg: is also an unknown"}));

TEST(StudyFile, UnknownMuscleInSegmentNamesIt) {
  std::string text = reference_text();
  text.replace(text.find("PM = [\"PM_{side}\"]"), 18, "PM = [\"psoas_{side}\"]");
  const std::string path = write_temp("bad_muscle", text);
  const StudyDefinition s = read_study_file(path);
  const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  try {
    build_case(m, s, s.cases[0]);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no muscle 'psoas_r'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace trunkfes

namespace trunkfes {
namespace {

// A muscle the model warns about at load (here a 0.1 mm optimal fibre length) may not
// be stimulated: a case that uses it is refused, naming the case, the channel and the muscle.
TEST(Study, CaseWithADegenerateMuscleIsRefused) {
  Model m = fx().model;
  m.muscles[static_cast<std::size_t>(m.find_muscle("ES_r"))].optimal_fiber_length = 1e-4;
  try {
    build_case(m, fx().study, find_case(fx().study, 1));
    FAIL() << "case 1 was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("case 1, channel ES_r: muscle 'ES_r'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be used: optimal fibre length"), std::string::npos) << e.what();
  }
  // Cases without it are built.
  for (const auto& def : fx().study.cases) {
    bool uses = false;
    for (const auto& ch : def.channels)
      for (const auto& seg : ch) uses = uses || seg == "ES";
    if (!uses) {
      EXPECT_NO_THROW(build_case(m, fx().study, def)) << def.id;
    }
  }
}

// A streamed run hands every posture once, in grid order, in blocks of the size asked,
// and its summaries are those of the in-memory run, whatever the block size and thread count.
TEST(Study, StreamedRunMatchesTheInMemoryRun) {
  StudyDefinition s = fx().study;
  s.pitch = {-25, 55, 5};
  s.roll = {0, 20, 5};
  const StudyResult whole = run_study(fx().model, s, {1, 8, 12}, 1);
  const StudyPlan plan = plan_study(fx().model, s, {1, 8, 12});
  for (long block : {1L, 7L, 1000L}) {
    long next = 0;
    std::size_t blocks = 0;
    const StudyResult streamed = run_study_streamed(
        fx().model, plan, 2,
        [&](long first, const std::vector<std::vector<PostureSolution>>& b) {
          ASSERT_EQ(first, next);
          ASSERT_EQ(b.size(), 3u);
          ++blocks;
          for (std::size_t c = 0; c < b.size(); ++c) {
            ASSERT_LE(static_cast<long>(b[c].size()), block);
            for (std::size_t i = 0; i < b[c].size(); ++i) {
              const PostureSolution& w = whole.cases[c].grid[static_cast<std::size_t>(first) + i];
              ASSERT_EQ(b[c][i].feasible, w.feasible);
              EXPECT_EQ(b[c][i].max_load, w.max_load);
              EXPECT_EQ(b[c][i].objective, w.objective);
            }
          }
          next += static_cast<long>(b[0].size());
        },
        {}, block);
    EXPECT_EQ(next, 17 * 5);
    EXPECT_EQ(blocks, static_cast<std::size_t>((17 * 5 + block - 1) / block));
    ASSERT_EQ(streamed.cases.size(), whole.cases.size());
    for (std::size_t c = 0; c < whole.cases.size(); ++c) {
      const CaseResult &a = streamed.cases[c], &b = whole.cases[c];
      EXPECT_TRUE(a.grid.empty());  // nothing kept per posture
      EXPECT_EQ(a.feasible_count, b.feasible_count);
      EXPECT_EQ(a.feasible_percent_of_case1, b.feasible_percent_of_case1);
      EXPECT_EQ(a.nominal_feasible, b.nominal_feasible);
      EXPECT_EQ(a.load_at_nominal, b.load_at_nominal);
      EXPECT_EQ(a.max_load, b.max_load);
      EXPECT_EQ(a.max_load_pitch_deg, b.max_load_pitch_deg);
      EXPECT_EQ(a.max_load_roll_deg, b.max_load_roll_deg);
      if (b.nominal_feasible) {
        EXPECT_EQ(a.max_flexion_deg, b.max_flexion_deg);
        EXPECT_EQ(a.max_extension_deg, b.max_extension_deg);
        EXPECT_EQ(a.max_lateral_bend_deg, b.max_lateral_bend_deg);
      }
    }
  }
  // What a streamed run holds does not grow with the grid beyond its summary bits.
  StudyDefinition big = s;
  big.pitch = {-25, 55, 0.1};
  big.roll = {0, 20, 0.016};
  const StudyPlan big_plan = plan_study(fx().model, big, {1});
  EXPECT_LT(estimated_streaming_bytes(fx().model, big_plan), 50e6);  // 10^6 postures, one case
}

// Split over processes (BlockShare): three shares, here threads exchanging their packs as
// MPI_Gatherv would, each solve their postures of every block; process 0 receives every solution,
// every field exactly as one process computes it, and the same summaries.
TEST(Study, SharesOfEachBlockGatherToTheWholeRun) {
  StudyDefinition s = fx().study;
  s.pitch = {-25, 55, 5};
  s.roll = {0, 20, 5};
  const StudyResult whole = run_study(fx().model, s, {1, 8, 12}, 1);
  const StudyPlan plan = plan_study(fx().model, s, {1, 8, 12});
  constexpr int kShares = 3;
  std::vector<std::vector<double>> packs(kShares);
  std::barrier sync(kShares);
  long compared = 0;
  StudyResult on_process0;
  std::vector<std::thread> processes;
  for (int index = 0; index < kShares; ++index)
    processes.emplace_back([&, index] {
      BlockShare share;
      share.index = index;
      share.count = kShares;
      share.gather = [&](const std::vector<double>& mine) {
        packs[static_cast<std::size_t>(index)] = mine;
        sync.arrive_and_wait();
        std::vector<std::vector<double>> all;
        if (index == 0) all = packs;
        sync.arrive_and_wait();  // nobody refills its pack before process 0 has them all
        return all;
      };
      PostureBlockSink sink;
      if (index == 0)
        sink = [&](long first, std::vector<std::vector<PostureSolution>>& b) {
          for (std::size_t c = 0; c < b.size(); ++c)
            for (std::size_t i = 0; i < b[c].size(); ++i, ++compared) {
              const PostureSolution &got = b[c][i], &w = whole.cases[c].grid[static_cast<std::size_t>(first) + i];
              ASSERT_EQ(got.feasible, w.feasible);
              EXPECT_EQ(got.trunk_pitch, w.trunk_pitch);
              EXPECT_EQ(got.trunk_roll, w.trunk_roll);
              EXPECT_EQ(got.required_moment, w.required_moment);
              EXPECT_EQ(got.gravity_moment, w.gravity_moment);
              EXPECT_EQ(got.passive_moment, w.passive_moment);
              EXPECT_EQ(got.excitation, w.excitation);
              EXPECT_EQ(got.force, w.force);
              EXPECT_EQ(got.at_upper_bound, w.at_upper_bound);
              EXPECT_EQ(got.at_lower_bound, w.at_lower_bound);
              EXPECT_EQ(got.objective, w.objective);
              EXPECT_EQ(got.constraint_moment, w.constraint_moment);
              EXPECT_EQ(got.constraint_passive, w.constraint_passive);
              EXPECT_EQ(got.max_load, w.max_load);
            }
        };
      StudyResult r = run_study_streamed(fx().model, plan, 1, sink, {}, 7, share);
      if (index == 0) on_process0 = std::move(r);
    });
  for (auto& t : processes) t.join();
  EXPECT_EQ(compared, 3 * 17 * 5);
  for (std::size_t c = 0; c < whole.cases.size(); ++c) {
    EXPECT_EQ(on_process0.cases[c].feasible_count, whole.cases[c].feasible_count);
    EXPECT_EQ(on_process0.cases[c].max_load, whole.cases[c].max_load);
    EXPECT_EQ(on_process0.cases[c].load_at_nominal, whole.cases[c].load_at_nominal);
  }
  BlockShare bad;
  bad.index = 3;
  bad.count = 3;
  EXPECT_THROW(run_study_streamed(fx().model, plan, 1, {}, {}, 0, bad), InputError);
}

// The recruitment criteria. On every posture of a coarse grid, cases 8 and 12 are held
// under each criterion exactly where the min-max LP (GLPK-tested simplex) finds the moments
// reachable, an independent check of the one feasible set; each criterion's excitations meet the
// moments and are optimal for it against the others' (the sum of squares is lowest for its own,
// the sum of cubes for its own, the largest excitation for min-max), and they differ.
TEST(Study, RecruitmentCriteriaShareFeasibilityAndOptimiseTheirOwn) {
  StudyDefinition s = fx().study;
  s.pitch = {-25, 55, 5};
  s.roll = {0, 20, 5};
  std::vector<StudyResult> runs;
  for (auto criterion : {RecruitmentCriterion::SumOfSquares, RecruitmentCriterion::SumOfCubes, RecruitmentCriterion::MinMax}) {
    s.criterion = criterion;
    runs.push_back(run_study(fx().model, s, {1, 8, 12}, 2));
  }
  SeatedWorkspace ws(fx().model);
  const SeatedSetup setup = make_study_setup(fx().model, s);
  long held = 0, differ = 0;
  for (std::size_t c = 1; c < 3; ++c) {
    const Case& k = runs[0].cases[c].c;
    for (std::size_t g = 0; g < runs[0].cases[c].grid.size(); ++g) {
      const PostureSolution& sq = runs[0].cases[c].grid[g];
      const PostureSolution& cu = runs[1].cases[c].grid[g];
      const PostureSolution& mm = runs[2].cases[c].grid[g];
      ASSERT_EQ(cu.feasible, sq.feasible) << g;
      ASSERT_EQ(mm.feasible, sq.feasible) << g;
      // The LP alone on the same moments.
      PostureSolution ev;
      evaluate_seated_posture(fx().model, setup, sq.trunk_pitch, sq.trunk_roll, ws, ev);
      build_channel_qp(k, ws.capacity, ws.channel_qp);
      const ChannelQp& qp = ws.channel_qp;
      ASSERT_FALSE(qp.used.empty());
      const MinMaxResult lp = solve_min_max(qp.D, qp.A, ev.required_moment, ws.min_max_lp, ws.qp);
      ASSERT_EQ(lp.solved, sq.feasible) << k.id << " at grid index " << g;
      if (!sq.feasible) continue;
      ++held;
      Eigen::VectorXd w(static_cast<Eigen::Index>(qp.used.size()));
      auto used = [&](const PostureSolution& p) {
        Eigen::VectorXd u(w.size());
        for (std::size_t j = 0; j < qp.used.size(); ++j) u[static_cast<Eigen::Index>(j)] = p.excitation[qp.used[j]];
        return u;
      };
      for (std::size_t j = 0; j < qp.used.size(); ++j) {
        double sum = 0;
        for (int i : k.channels[static_cast<std::size_t>(qp.used[j])].muscles)
          sum += std::pow(0.5 * ws.capacity.weight[static_cast<std::size_t>(i)], 1.5);
        w[static_cast<Eigen::Index>(j)] = sum;
      }
      const Eigen::VectorXd usq = used(sq), ucu = used(cu), umm = used(mm);
      for (const Eigen::VectorXd* u : {&usq, &ucu, &umm})
        EXPECT_LE((qp.A * *u - ev.required_moment).lpNorm<Eigen::Infinity>(), 1e-6 * std::max(1.0, ev.required_moment.norm()));
      auto squares = [&](const Eigen::VectorXd& u) { return 0.5 * u.dot(qp.D.cwiseProduct(u)); };
      auto cubes = [&](const Eigen::VectorXd& u) { return (w.array() * u.array().cube()).sum(); };
      const double tol = 1e-9;
      EXPECT_LE(squares(usq), squares(ucu) * (1 + tol) + 1e-15) << g;
      EXPECT_LE(squares(usq), squares(umm) * (1 + tol) + 1e-15) << g;
      EXPECT_LE(cubes(ucu), cubes(usq) * (1 + tol) + 1e-15) << g;
      EXPECT_LE(cubes(ucu), cubes(umm) * (1 + tol) + 1e-15) << g;
      EXPECT_LE(umm.maxCoeff(), usq.maxCoeff() * (1 + 1e-7) + 1e-12) << g;
      EXPECT_LE(umm.maxCoeff(), ucu.maxCoeff() * (1 + 1e-7) + 1e-12) << g;
      EXPECT_NEAR(cu.objective, cubes(ucu), 1e-12 * std::max(1.0, cubes(ucu)));
      EXPECT_NEAR(mm.objective, umm.maxCoeff(), 1e-15);
      differ += (ucu - usq).lpNorm<Eigen::Infinity>() > 1e-3;
    }
  }
  EXPECT_GT(held, 50);
  EXPECT_GT(differ, held / 2);  // the criteria choose differently where they can
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(runs[1].cases[c].feasible_count, runs[0].cases[c].feasible_count);
    EXPECT_EQ(runs[2].cases[c].feasible_count, runs[0].cases[c].feasible_count);
    EXPECT_EQ(runs[1].cases[c].load_at_nominal, runs[0].cases[c].load_at_nominal);  // the load LP: feasibility only
  }
}

// Same inputs, same numbers, whatever the thread count; summaries consistent with the grid.
TEST(Study, DeterministicAcrossThreadsAndConsistent) {
  StudyDefinition s = fx().study;
  s.pitch = {-25, 55, 5};
  s.roll = {0, 20, 5};
  const StudyResult one = run_study(fx().model, s, {1, 8, 12}, 1);
  const StudyResult two = run_study(fx().model, s, {1, 8, 12}, 2);
  ASSERT_EQ(one.cases.size(), 3u);
  for (std::size_t c = 0; c < one.cases.size(); ++c)
    for (std::size_t g = 0; g < one.cases[c].grid.size(); ++g) {
      const auto &a = one.cases[c].grid[g], &b = two.cases[c].grid[g];
      ASSERT_EQ(a.feasible, b.feasible);
      EXPECT_EQ(a.max_load, b.max_load);
      for (Eigen::Index k = 0; k < a.excitation.size(); ++k) EXPECT_EQ(a.excitation[k], b.excitation[k]);
    }
  const CaseResult& c1 = one.cases[0];
  EXPECT_EQ(c1.c.id, 1);
  EXPECT_DOUBLE_EQ(c1.feasible_percent_of_case1, 100.0);
  int count = 0;
  for (const auto& p : c1.grid) count += p.feasible;
  EXPECT_EQ(count, c1.feasible_count);
  // Fewer channels cannot hold more postures than every segment on its own.
  for (const auto& c : one.cases) EXPECT_LE(c.feasible_count, c1.feasible_count) << c.c.id;
  // The connected extent lies inside the grid and includes the nominal posture when it is feasible.
  for (const auto& c : one.cases)
    if (c.nominal_feasible) {
      EXPECT_GE(c.max_flexion_deg, 0.0);
      EXPECT_LE(c.max_flexion_deg, 55.0);
      EXPECT_LE(c.max_extension_deg, 25.0);
      EXPECT_LE(c.max_lateral_bend_deg, 20.0);
    }
}

// `trunkfes track`'s two stages, case 8.
TrackedMotion track(const RecordedMotion& motion, const std::string& pitch_column, const std::string& roll_column, int threads) {
  const StudyPlan plan = plan_study(fx().model, fx().study, {8});
  return track_motion(fx().model, plan, 8, motion_frames(fx().model, plan, motion, pitch_column, roll_column), threads);
}

// A recorded motion is solved frame by frame exactly as the grid postures
// are; radians and degrees files agree; mirrored frames swap the sides.
TEST(Track, FramesMatchPostureSolvesAndMirror) {
  RecordedMotion deg;
  deg.label = "deg.mot";
  deg.angles = AngleUnit::Degrees;
  deg.columns = {"time", "flex", "bend"};
  deg.rows = {{0.0, 0.0, 0.0}, {0.1, 20.0, 7.0}, {0.2, 20.0, -7.0}, {0.3, -10.0, 3.0}, {0.4, 60.0, 0.0}};
  RecordedMotion rad = deg;
  rad.label = "rad.mot";
  rad.angles = AngleUnit::Radians;
  for (auto& r : rad.rows) r[1] *= kDeg, r[2] *= kDeg;
  const TrackedMotion a = track(deg, "flex", "bend", 1);
  const TrackedMotion b = track(rad, "flex", "bend", 2);
  ASSERT_EQ(a.frames.size(), 5u);
  const Case c8 = fx().case_of(8);
  SeatedWorkspace ws(fx().model);
  int feasible = 0;
  for (std::size_t f = 0; f < 5; ++f) {
    EXPECT_DOUBLE_EQ(a.time[f], deg.rows[f][0]);
    const PostureSolution s = solve_posture(fx().model, fx().setup, c8, deg.rows[f][1] * kDeg, deg.rows[f][2] * kDeg, ws);
    ASSERT_EQ(a.frames[f].feasible, s.feasible) << f;
    ASSERT_EQ(b.frames[f].feasible, s.feasible) << f;
    feasible += s.feasible;
    EXPECT_NEAR(a.frames[f].max_load, s.max_load, 1e-9);
    EXPECT_NEAR(b.frames[f].max_load, s.max_load, 1e-6);
    for (Eigen::Index k = 0; k < s.excitation.size() && s.feasible; ++k) {
      EXPECT_EQ(a.frames[f].excitation[k], s.excitation[k]);
      EXPECT_NEAR(b.frames[f].excitation[k], s.excitation[k], 1e-9);
    }
  }
  EXPECT_GE(feasible, 3);  // nominal and the moderate postures
  // Frames 1 and 2 are mirror images: channel k of one side <-> the same channel of the other.
  const auto n = static_cast<Eigen::Index>(c8.channels.size()) / 2;
  ASSERT_TRUE(a.frames[1].feasible && a.frames[2].feasible);
  for (Eigen::Index k = 0; k < n; ++k) {
    EXPECT_NEAR(a.frames[1].excitation[k], a.frames[2].excitation[k + n], 1e-9) << c8.channels[static_cast<std::size_t>(k)].name;
    EXPECT_NEAR(a.frames[1].excitation[k + n], a.frames[2].excitation[k], 1e-9);
  }
  try {
    track(deg, "pitch", "bend", 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("deg.mot: no column 'pitch', and no column names a coordinate of the study's posture "
                                         "angles (columns: time, flex, bend)"),
              std::string::npos)
        << e.what();
  }
  // A frame the model does not cover (a value of 1e308, NaN) is an error naming the frame, not a NaN answer.
  for (const double bad : {1e308, std::nan("")}) {
    RecordedMotion wild = deg;
    wild.label = "wild.mot";
    wild.rows[3][1] = bad;
    try {
      track(wild, "flex", "bend", 2);
      ADD_FAILURE() << "a frame at " << bad << " deg was solved";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("wild.mot: frame 4 (time 0.3): trunk pitch"), std::string::npos) << e.what();
    }
  }
}

// A motion of model coordinates (as inverse kinematics writes it) gives the same frames as
// its trunk pitch and roll: the [seated] sums map coordinates back to the posture.
TEST(Track, ModelCoordinatesMapBackToThePosture) {
  const std::vector<std::pair<double, double>> postures = {{0, 0}, {20, 7}, {-10, 3}, {45, 15}};
  RecordedMotion angles, coords;
  angles.angles = coords.angles = AngleUnit::Degrees;
  angles.label = "angles.mot";
  coords.label = "coords.mot";
  angles.columns = {"time", "trunk_pitch", "trunk_roll"};
  // The free coordinates and two coupled levels, as recorded.
  coords.columns = {"time", "pelvic_pitch", "L5_S1_flexion", "L5_S1_lateral_bending", "L3_L4_flexion", "T12_L1_lateral_bending"};
  for (std::size_t f = 0; f < postures.size(); ++f) {
    angles.rows.push_back({0.1 * f, postures[f].first, postures[f].second});
    std::vector<double> q;
    apply_posture(fx().model, fx().setup.configuration, postures[f].first * kDeg, postures[f].second * kDeg, q);
    std::vector<double> row = {0.1 * f};
    for (std::size_t k = 1; k < coords.columns.size(); ++k)
      row.push_back(q[fx().model.find_coordinate(coords.columns[k])] / kDeg);
    coords.rows.push_back(row);
  }
  const TrackedMotion a = track(angles, "trunk_pitch", "trunk_roll", 1);
  const TrackedMotion b = track(coords, "trunk_pitch", "trunk_roll", 2);
  EXPECT_FALSE(a.from_coordinates);
  ASSERT_TRUE(b.from_coordinates);
  int feasible = 0;
  for (std::size_t f = 0; f < postures.size(); ++f) {
    EXPECT_NEAR(b.frames[f].trunk_pitch, postures[f].first * kDeg, 1e-12);
    EXPECT_NEAR(b.frames[f].trunk_roll, postures[f].second * kDeg, 1e-12);
    EXPECT_NEAR(b.recorded[f].pelvic_pitch, postures[f].first / 3.22 * kDeg, 1e-12);
    ASSERT_EQ(a.frames[f].feasible, b.frames[f].feasible) << f;
    feasible += a.frames[f].feasible;
    for (Eigen::Index k = 0; k < a.frames[f].excitation.size() && a.frames[f].feasible; ++k)
      EXPECT_NEAR(a.frames[f].excitation[k], b.frames[f].excitation[k], 1e-9);
  }
  EXPECT_GE(feasible, 2);
  // A recorded split unlike the rhythm (all pelvis) keeps its total: pitch = pelvic + lumbar.
  RecordedMotion pelvis_only = coords;
  pelvis_only.columns = {"time", "pelvic_pitch"};
  pelvis_only.label = "p.mot";
  pelvis_only.rows = {{0.0, 12.0}};
  const TrackedMotion c = track(pelvis_only, "trunk_pitch", "trunk_roll", 1);
  EXPECT_NEAR(c.frames[0].trunk_pitch, 12 * kDeg, 1e-12);
  EXPECT_NEAR(c.recorded[0].pelvic_pitch, 12 * kDeg, 1e-12);
  EXPECT_NEAR(c.recorded[0].lumbar_pitch, 0.0, 1e-12);
  // Its pelvic pitch departs from the rhythm's by 12 - 12 / 3.22 deg; the rhythm's own split by 0.
  EXPECT_NEAR(c.worst_pelvic_pitch_difference, (12 - 12 / 3.22) * kDeg, 1e-12);
  EXPECT_NEAR(b.worst_pelvic_pitch_difference, 0.0, 1e-12);
  EXPECT_EQ(a.worst_pelvic_pitch_difference, 0.0);
}

}  // namespace
}  // namespace trunkfes

namespace trunkfes {
namespace {

// The report's mirror: the built-in study is found left/right symmetric, with the
// lateral-bend and twist moments changing sign; the rule then predicts the answer at postures the
// check did not sample; a model made asymmetric is caught, naming what differs.
TEST(Mirror, ReferenceStudyIsSymmetricAndTheRulePredictsTheOtherSide) {
  const StudyPlan plan = plan_study(fx().model, fx().study, {1, 8, 12, 23});
  const MirrorSymmetry m = check_mirror_symmetry(fx().model, plan);
  ASSERT_TRUE(m.symmetric) << m.reason;
  EXPECT_EQ(plan.header.dof_names,
            (std::vector<std::string>{"pelvic_pitch", "L5S1_flexion", "L5S1_lateral_bend", "L5S1_axial_twist"}));
  EXPECT_EQ(m.dof_sign, (std::vector<int>{1, 1, -1, -1}));
  EXPECT_EQ(m.constraint_axis_sign, (std::vector<int>{1, -1, -1}));
  ASSERT_EQ(m.channel_mirror.size(), 4u);
  EXPECT_EQ(m.channel_mirror[1], (std::vector<int>{4, 5, 6, 7, 0, 1, 2, 3}));
  SeatedWorkspace ws(fx().model);
  int feasible = 0;
  for (std::size_t ci = 0; ci < plan.header.cases.size(); ++ci) {
    const Case& c = plan.header.cases[ci].c;
    std::vector<int> muscles;  // the case's muscles in channel order (the case table's force columns)
    for (const auto& ch : c.channels) muscles.insert(muscles.end(), ch.muscles.begin(), ch.muscles.end());
    // Off the check's own samples; (2, 6) near nominal, which every case holds, so that no case's
    // comparison is left empty whatever the others' regions.
    for (const auto& [pitch, roll] : {std::pair{7.0, 3.0}, std::pair{-13.0, 11.0}, std::pair{33.0, 17.0}, std::pair{2.0, 6.0}}) {
      const PostureSolution plus = solve_posture(fx().model, plan.setup, c, pitch * kDeg, roll * kDeg, ws);
      const PostureSolution minus = solve_posture(fx().model, plan.setup, c, pitch * kDeg, -roll * kDeg, ws);
      ASSERT_EQ(plus.feasible, minus.feasible) << c.id << " " << pitch << " " << roll;
      for (Eigen::Index j = 0; j < 4; ++j)
        EXPECT_NEAR(minus.required_moment[j], m.dof_sign[static_cast<std::size_t>(j)] * plus.required_moment[j], 1e-9);
      if (!plus.feasible) continue;
      ++feasible;
      EXPECT_NEAR(minus.max_load, plus.max_load, 1e-7 * plus.max_load);
      for (std::size_t k = 0; k < c.channels.size(); ++k)
        EXPECT_NEAR(minus.excitation[m.channel_mirror[ci][k]], plus.excitation[static_cast<Eigen::Index>(k)], 1e-8)
            << c.id << " " << c.channels[k].name;
      for (std::size_t i = 0; i < muscles.size(); ++i)
        EXPECT_NEAR(minus.force[muscles[static_cast<std::size_t>(m.muscle_mirror[ci][i])]], plus.force[muscles[i]], 1e-6);
      for (Eigen::Index l = 0; l < plus.constraint_moment.rows(); ++l)
        for (Eigen::Index a = 0; a < 3; ++a)
          EXPECT_NEAR(minus.constraint_moment(l, a),
                      m.constraint_axis_sign[static_cast<std::size_t>(a)] * plus.constraint_moment(l, a),
                      1e-7 * std::max(1.0, std::abs(plus.constraint_moment(l, a))));
    }
  }
  EXPECT_GE(feasible, 6);

  Model lopsided = fx().model;
  lopsided.muscles[static_cast<std::size_t>(lopsided.find_muscle("ES_r"))].max_isometric_force *= 1.2;
  const MirrorSymmetry n = check_mirror_symmetry(lopsided, plan_study(lopsided, fx().study, {1, 8}));
  EXPECT_FALSE(n.symmetric);
  EXPECT_NE(n.reason.find("case 1 at pitch"), std::string::npos) << n.reason;
  EXPECT_NE(n.reason.find("differs"), std::string::npos) << n.reason;

  StudyDefinition one_sided = fx().study;
  one_sided.sides = {"r"};
  const MirrorSymmetry o = check_mirror_symmetry(fx().model, plan_study(fx().model, one_sided, {1}));
  EXPECT_FALSE(o.symmetric);
  EXPECT_EQ(o.reason, "the study has 1 side(s), not two");
}

}  // namespace
}  // namespace trunkfes
