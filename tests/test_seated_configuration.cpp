// The general seated configuration (study file [seated]): posture -> coordinates
// through the model's couplers, the seat body's frame for gravity and the hand
// load, equilibrium DOF directions, and the errors a bad configuration gives.
// Checked analytically on a toy whose root is the pelvis, against finite
// differences of the potential energy in the seat's frame, and on the
// 318-fascicle lumbar model (skipped without ../shared).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

using test::read_text;

using test::toy_study;

struct Seated {
  StudyDefinition study;
  Model model;
  SeatedSetup setup;
  explicit Seated(const StudyDefinition& s)
      : study(s), model(read_osim_file(s.model_path)), setup(make_study_setup(model, study)) {}
};

// Seat-frame potential energy of gravity and work of a unit hand load, for finite differences.
struct SeatFrameEnergy {
  double gravity = 0, hand = 0;
};
SeatFrameEnergy seat_frame_energy(const Model& m, const SeatedSetup& s, const std::vector<double>& q) {
  KinematicsWorkspace k = make_kinematics_workspace(m);
  k.q = q;
  compute_kinematics(m, k, KinematicsLevel::Poses);
  const Transform seat = k.body_in_ground[s.seat_body];
  const Vec3 g_seat = s.seat_orientation_nominal.transpose() * s.gravity_nominal;  // gravity, fixed in the seat's frame
  SeatFrameEnergy e;
  for (std::size_t b = 1; b < m.bodies.size(); ++b) {
    const Vec3 p = seat.R.transpose() * (k.body_in_ground[b].apply(m.bodies[b].mass_center) - seat.p);
    e.gravity -= m.bodies[b].mass * g_seat.dot(p);
  }
  for (const auto& h : s.hand_points) {
    const Vec3 p = seat.R.transpose() * (k.body_in_ground[h.body].apply(h.point) - seat.p);
    e.hand -= (g_seat / g_seat.norm()).dot(p) / static_cast<double>(s.hand_points.size());
  }
  return e;
}

// Gravity and hand-load moments about every equilibrium DOF equal minus the
// derivative of the seat-frame energy along the DOF's direction (central
// differences, couplers not applied: joint level).
void expect_moments_match_energy(const Seated& x, const std::vector<std::pair<double, double>>& postures) {
  SeatedWorkspace ws(x.model);
  for (const auto& [pitch, roll] : postures) {
    PostureSolution sol;
    evaluate_seated_posture(x.model, x.setup, pitch * kDeg, roll * kDeg, ws, sol);
    const Eigen::VectorXd load = seated_hand_load_moment(x.model, x.setup, ws.pose.kin);
    const std::vector<double> q = ws.pose.kin.q;
    for (std::size_t j = 0; j < x.setup.dofs.size(); ++j) {
      const double h = 1e-6;
      std::vector<double> qp = q, qm = q;
      for (const auto& [k, w] : x.setup.dofs[j].direction.terms) {
        qp[k] += h * w;
        qm[k] -= h * w;
      }
      const SeatFrameEnergy ep = seat_frame_energy(x.model, x.setup, qp), em = seat_frame_energy(x.model, x.setup, qm);
      const double fd_gravity = -(ep.gravity - em.gravity) / (2 * h), fd_hand = -(ep.hand - em.hand) / (2 * h);
      EXPECT_NEAR(sol.gravity_moment[static_cast<Eigen::Index>(j)], fd_gravity, 1e-6 * std::max(1.0, std::abs(fd_gravity)))
          << x.setup.dofs[j].name << " at " << pitch << ", " << roll;
      EXPECT_NEAR(load[static_cast<Eigen::Index>(j)], fd_hand, 1e-7) << x.setup.dofs[j].name << " at " << pitch << ", " << roll;
    }
  }
}

TEST(SeatedConfiguration, ToyRootedAtThePelvisPitchesAboutTheHipAxis) {
  const Seated x(read_study_string(toy_study(), "toy_study.toml"));
  const Model& m = x.model;
  const int pelvis = m.find_body("pelvis"), thigh = m.find_body("thigh"), trunk = m.find_body("trunk"),
            chest = m.find_body("chest");
  const int hip = m.find_coordinate("hip_flexion");
  SeatedWorkspace ws(m);
  Mat3 seat0 = Mat3::Zero();
  for (double pitch : {-10.0, 0.0, 20.0, 40.0})
    for (double roll : {0.0, 8.0}) {
      PostureSolution sol;
      evaluate_seated_posture(m, x.setup, pitch * kDeg, roll * kDeg, ws, sol);
      const auto& k = ws.pose.kin;
      const double pelvic = pitch / 3.22;
      // Posture -> coordinates: hip flexion = femur angle + pelvic pitch; the thigh never turns.
      EXPECT_NEAR(k.q[hip], (64.0 + pelvic) * kDeg, 1e-12);
      if (pitch == -10.0 && roll == 0.0) seat0 = k.body_in_ground[thigh].R;
      EXPECT_LT((k.body_in_ground[thigh].R - seat0).norm(), 1e-12);
      const TrunkPosture tp = posture_of(x.setup.configuration, k.q);
      EXPECT_NEAR(tp.pitch, pitch * kDeg, 1e-12);
      EXPECT_NEAR(tp.roll, roll * kDeg, 1e-12);
      EXPECT_NEAR(tp.pelvic_pitch, pelvic * kDeg, 1e-12);
      // Analytic: gravity pitches the upper body about the hip centre H (the thigh's origin)
      // by sum m g (x_c - x_H); the thigh and shank, fixed to the seat, add nothing.
      const Vec3 H = k.body_in_ground[thigh].p;
      const double g = -m.gravity.y();
      double expected = 0;
      for (int b : {pelvis, trunk, chest})
        expected += m.bodies[b].mass * g * (k.body_in_ground[b].apply(m.bodies[b].mass_center).x() - H.x());
      EXPECT_NEAR(sol.gravity_moment[0], expected, 1e-9 * std::abs(expected)) << pitch << " " << roll;
      // A unit downward load at the chest's origin: moment arm = its forward distance from H.
      const Eigen::VectorXd load = seated_hand_load_moment(m, x.setup, k);
      EXPECT_NEAR(load[0], k.body_in_ground[chest].p.x() - H.x(), 1e-12);
    }
  expect_moments_match_energy(x, {{-10, 0}, {25, 8}});
}

// A nonlinear coupler: setting an angle iterates until its sum is met.
TEST(SeatedConfiguration, AnglesThroughANonlinearCouplerAreMet) {
  std::string model = read_text(test::test_data("toy_leg.osim"));
  const std::string from = "<y> -0.3 0 0.3 </y>";
  ASSERT_NE(model.find(from), std::string::npos);
  model.replace(model.find(from), from.size(), "<y> -0.2 0 0.45 </y>");  // thoracic bend: a curved rhythm
  const std::string path = (std::filesystem::temp_directory_path() / "trunkfes_toy_nonlinear.osim").string();
  { std::ofstream(path) << model; }
  std::string text = toy_study();
  text.replace(text.find(test::test_data("toy_leg.osim").string()), test::test_data("toy_leg.osim").string().size(), path);
  text.replace(text.find("trunk_roll = { sum = { lumbar_bending = 1 } }"), 45,
               "trunk_roll = { sum = { lumbar_bending = 1, thoracic_bending = 1 } }");
  const Seated x(read_study_string(text, "toy_nonlinear.toml"));
  std::vector<double> q;
  for (double roll : {-20.0, -5.0, 0.0, 7.0, 25.0}) {
    apply_posture(x.model, x.setup.configuration, 10 * kDeg, roll * kDeg, q);
    EXPECT_NEAR(posture_of(x.setup.configuration, q).roll, roll * kDeg, 1e-12) << roll;
    EXPECT_NEAR(posture_of(x.setup.configuration, q).pitch, 10 * kDeg, 1e-12) << roll;
  }
  std::filesystem::remove(path);
}

TEST(SeatedConfiguration, BuiltInModelMomentsMatchSeatFrameEnergy) {
  const Seated x(read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml"));
  EXPECT_EQ(x.setup.seat_body, 0);
  EXPECT_EQ(x.setup.dofs.size(), 4u);
  EXPECT_EQ(x.setup.coupled_levels.size(), 5u);
  expect_moments_match_energy(x, {{-20, 0}, {0, 0}, {30, 10}, {55, 20}});
}

TEST(SeatedConfiguration, SeatedPelvicTiltLeansThePelvisBackAndKeepsTheThoraxUpright) {
  // A seated pelvic tilt t (the literature study's 18.3 deg): gravity, seen from the model, turns
  // by t about the pelvic pitch axis (z) so that the pelvis leans back (seen from it, gravity
  // pulls towards its back: a -x part); the lumbar spine flexes t at nominal; the thorax is then as
  // upright relative to gravity as the untilted model's at lumbar neutral.
  const Seated x(read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/literature_strength.toml"));
  const Model& m = x.model;
  const Vec3 g = x.setup.gravity_nominal;
  EXPECT_NEAR(g.norm(), m.gravity.norm(), 1e-12);
  EXPECT_NEAR(std::acos(g.dot(m.gravity) / g.squaredNorm()) / kDeg, 18.3, 1e-9);
  EXPECT_NEAR(g.z(), 0.0, 1e-12);
  EXPECT_LT(g.x(), 0.0);
  KinematicsWorkspace k = make_kinematics_workspace(m);
  apply_posture(m, x.setup.configuration, 0.0, 0.0, k.q);
  compute_kinematics(m, k, KinematicsLevel::Poses);
  const Mat3 thorax = k.body_in_ground[m.find_body("thorax")].R;
  KinematicsWorkspace k0 = make_kinematics_workspace(m);
  k0.q = m.default_coordinates();
  compute_kinematics(m, k0, KinematicsLevel::Poses);
  const Mat3 thorax_neutral = k0.body_in_ground[m.find_body("thorax")].R;
  // The thorax's long axis against gravity, tilted model vs untilted at neutral.
  const Vec3 axis = thorax.col(1), axis0 = thorax_neutral.col(1);
  EXPECT_NEAR(axis.dot(-g.normalized()), axis0.dot(-m.gravity.normalized()), 1e-9);
}

TEST(SeatedConfiguration, RecordedCoordinatesGiveTheirPosture) {
  const Seated x(read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml"));
  const Model& m = x.model;
  const SeatedConfiguration& c = x.setup.configuration;
  const int pelvis = m.find_coordinate("pelvic_pitch"), l5 = m.find_coordinate("L5_S1_flexion");
  const int l4 = m.find_coordinate("L4_L5_flexion"), knee = m.find_coordinate("knee_flexion_r");
  // Only the free coordinates recorded: the coupled levels follow the White & Panjabi ratios, so the
  // lumbar flexion is L5-S1 flexion x (12+12+14+15+16+17)/17, and the posture's lumbar pitch is that
  // less the nominal flexion of the seated spine (the study's seated pelvic tilt, calibrated at 2 deg).
  ASSERT_NEAR(c.nominal_lumbar_pitch, 2.0 * kDeg, 1e-15);
  const TrunkPosture a = posture_of_recorded(m, c, {{pelvis, 10 * kDeg}, {l5, 3 * kDeg}});
  EXPECT_NEAR(a.pelvic_pitch, 10 * kDeg, 1e-12);
  EXPECT_NEAR(a.lumbar_pitch, 3 * kDeg * 86.0 / 17.0 - c.nominal_lumbar_pitch, 1e-9);
  // Nothing recorded: the nominal posture.
  const TrunkPosture n = posture_of_recorded(m, c, {});
  EXPECT_NEAR(n.pitch, 0.0, 1e-12);
  EXPECT_NEAR(a.pitch, a.pelvic_pitch + a.lumbar_pitch, 1e-15);
  // A recorded coupled coordinate keeps its recorded value: L4-L5 at 5 deg instead of 3 x 16/17.
  const TrunkPosture b = posture_of_recorded(m, c, {{pelvis, 10 * kDeg}, {l5, 3 * kDeg}, {l4, 5 * kDeg}});
  EXPECT_NEAR(b.lumbar_pitch - a.lumbar_pitch, (5.0 - 3.0 * 16.0 / 17.0) * kDeg, 1e-9);
  EXPECT_TRUE(measures_posture(m, c, pelvis));
  EXPECT_TRUE(measures_posture(m, c, l4));  // in the lumbar sum
  EXPECT_TRUE(measures_posture(m, c, l5));  // in the sum, and drives the coupled levels
  EXPECT_FALSE(measures_posture(m, c, knee));
}

TEST(SeatedConfiguration, LumbarFasciclesModelSeatedOnTheFemur) {
  TRUNKFES_REQUIRE_REFERENCE("Model_Pose2Sim_muscles_flex.osim");
  const Seated x(read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/lumbar_fascicles.toml"));
  const Model& m = x.model;
  EXPECT_EQ(m.bodies[x.setup.seat_body].name, "femur_r");
  EXPECT_EQ(x.setup.coupled_levels.size(), 5u);  // L4/L5 ... L1/T12 follow L5/S1 through the model's couplers
  EXPECT_EQ(x.setup.hand_points.size(), 2u);
  const int l5 = m.find_coordinate("L5_S1_Flex_Ext"), l4 = m.find_coordinate("L4_L5_Flex_Ext");
  const int hip_r = m.find_coordinate("hip_flexion_r"), hip_l = m.find_coordinate("hip_flexion_l");
  const int tilt = m.find_coordinate("pelvis_tilt"), femur = m.find_body("femur_r"), femur_l = m.find_body("femur_l");
  SeatedWorkspace ws(m);
  PostureSolution first;
  evaluate_seated_posture(m, x.setup, -25.0 * kDeg, 0.0, ws, first);
  const Mat3 femur_l_first = ws.pose.kin.body_in_ground[femur_l].R;  // every posture keeps it
  for (double pitch : {-25.0, 0.0, 30.0, 55.0})
    for (double roll : {0.0, 20.0}) {
      PostureSolution sol;
      evaluate_seated_posture(m, x.setup, pitch * kDeg, roll * kDeg, ws, sol);
      const auto& q = ws.pose.kin.q;
      const double pelvic = pitch / 3.22 * kDeg;
      EXPECT_NEAR(-q[tilt], pelvic, 1e-12);  // pelvis_tilt is positive backwards in this model
      EXPECT_NEAR(q[hip_r], 64 * kDeg + pelvic, 1e-12);
      EXPECT_NEAR(q[hip_l], q[hip_r], 1e-12);
      // The model's rhythm (reference/models/README.md): L4/L5 = 1.8571 x L5/S1.
      EXPECT_NEAR(q[l4], 1.8571 * q[l5], 1e-4 * std::abs(q[l5]) + 1e-12);
      const TrunkPosture tp = posture_of(x.setup.configuration, q);
      EXPECT_NEAR(tp.pitch, pitch * kDeg, 1e-12);
      EXPECT_NEAR(tp.roll, roll * kDeg, 1e-12);
      // Both femurs keep their orientation in ground: the seat does not turn.
      EXPECT_LT((ws.pose.kin.body_in_ground[femur].R - x.setup.seat_orientation_nominal).norm(), 1e-12);
      EXPECT_LT((ws.pose.kin.body_in_ground[femur_l].R - femur_l_first).norm(), 1e-12);
    }
  expect_moments_match_energy(x, {{-20, 0}, {30, 10}, {50, 20}});
  // Every reference segment finds its fascicles; ES is the 38 iliocostalis and longissimus fascicles of a side.
  EXPECT_EQ(segment_muscles(m, x.study, "ES", "r").size(), 38u);
  for (const auto& seg : x.study.segment_order) EXPECT_FALSE(segment_muscles(m, x.study, seg, "l").empty()) << seg;
  const Case c1 = build_case(m, x.study, find_case(x.study, 1));
  EXPECT_EQ(c1.channels.size(), 36u);
}

using BadSetup = test::BadEdit;
class SeatedSetupErrors : public ::testing::TestWithParam<BadSetup> {};

// A configuration that parses but does not fit the model names the study file and what is wrong.
TEST_P(SeatedSetupErrors, NameTheStudyAndTheCoordinate) {
  const std::string path = std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml";
  std::string text = read_text(path);
  const auto pos = text.find(GetParam().from);
  ASSERT_NE(pos, std::string::npos) << GetParam().from;
  text.replace(pos, std::string(GetParam().from).size(), GetParam().to);
  const StudyDefinition s = read_study_string(text, path);
  const Model m = read_osim_file(s.model_path);
  try {
    const SeatedSetup setup = make_study_setup(m, s);
    for (const auto& d : s.cases) (void)build_case(m, s, d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reference.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SeatedSetupErrors,
    ::testing::Values(
        BadSetup{"seat_body = \"ground\"", "seat_body = \"chair\"", "seat_body: the model has no body 'chair'"},
        BadSetup{"pelvic_pitch = { sum = { pelvic_pitch = 1 } }", "pelvic_pitch = { sum = { pelvic_tilt = 1 } }",
                 "pelvic_pitch.sum: the model has no coordinate 'pelvic_tilt'"},
        BadSetup{"lumbar_pitch = { sum = {", "lumbar_pitch = { move = { L4_L5_flexion = 1 }, sum = {",
                 "lumbar_pitch.move: coordinate 'L4_L5_flexion' is not free"},
        BadSetup{"trunk_roll = { sum = {", "trunk_roll = { move = { L5_S1_axial_rotation = 1 }, sum = {",
                 "trunk_roll: moving the 'move' coordinates does not change the sum"},
        BadSetup{"pelvic_pitch = { sum = { pelvic_pitch = 1 } }",
                 "pelvic_pitch = { sum = { pelvic_pitch = 1, L5_S1_flexion = 1 } }",
                 "pelvic_pitch: the sum depends on more than one free coordinate"},
        BadSetup{"pelvic_pitch = { sum = { pelvic_pitch = 1 } }",
                 "pelvic_pitch = { sum = { pelvic_pitch = 1, L5_S1_flexion = 1 }, move = { pelvic_pitch = 1 } }",
                 "setting lumbar_pitch also changes pelvic_pitch"},
        BadSetup{"others = \"default\"", "others = \"default\"\nfixed_m = { femur_angle_r = 0.1 }",
                 "fixed_m: coordinate 'femur_angle_r' is rotational: give it in fixed_deg"},
        BadSetup{"others = \"default\"", "others = \"default\"\nfixed_deg = { L4_L5_flexion = 3 }",
                 "fixed_deg: coordinate 'L4_L5_flexion' is coupled"},
        BadSetup{"direction = { L5_S1_flexion = 1 }", "direction = { L5_S1_flex = 1 }",
                 "equilibrium DOF 'L5S1_flexion' direction: the model has no coordinate 'L5_S1_flex'"},
        BadSetup{"\"/bodyset/arm_l/hand_load_point\"]", "\"/bodyset/arm_l/palm\"]",
                 "hand_load_points: no frame or body '/bodyset/arm_l/palm'"},
        BadSetup{"ES = [\"ES_{side}\"]", "ES = [\"ES_*_{side}\"]", "segment 'ES': the model has no muscle matching 'ES_*_r'"},
        BadSetup{"LD1 = [\"LD1_{side}\"]", "LD1 = [\"LD*_{side}\"]", "muscle 'LD2_r' is in two channels (LD1_r, LD2_r)"}));

TEST(SegmentPatterns, StarMatchesAnyRunOfCharacters) {
  std::string text = read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  text.replace(text.find("G1 = [\"G1_{side}\"]"), 18, "G1 = [\"G*_{side}\"]");
  const StudyDefinition s = read_study_string(text, std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  const Model m = read_osim_file(s.model_path);
  std::vector<std::string> names;
  for (int i : segment_muscles(m, s, "G1", "l")) names.push_back(m.muscles[i].name);
  EXPECT_EQ(names, (std::vector<std::string>{"G1_l", "G2_l", "G3_l"}));
  EXPECT_EQ(segment_muscles(m, s, "ES", "r").size(), 1u);
}

}  // namespace
}  // namespace trunkfes
