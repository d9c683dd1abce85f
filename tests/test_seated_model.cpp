// The project's seated trunk-hip model (models/seated_trunk_hip.osim): the
// structure the reference study prescribes, Table 1's parameters, the lumbar
// rhythm, signs, symmetry, and the modelling assumptions the generator makes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <trunkfes/posture/posture.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

const Model& seated() {
  static const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  return m;
}

struct Row {
  const char* name;
  double l0, lst, alpha_deg, fmax;
};
// Lambrecht et al. 2009.
const Row kTable1[] = {{"ES", 0.127, 0.325, 13.0, 1497.0}, {"LD1", 0.328, 0.111, 0.0, 115.2}, {"LD2", 0.321, 0.142, 0.0, 121.0},
                       {"RA", 0.280, 0.076, 0.0, 149.6},   {"EO", 0.129, 0.029, 0.0, 150.7},  {"IO", 0.091, 0.031, 0.0, 125.0},
                       {"QL", 0.073, 0.045, 7.4, 368.6},   {"G1", 0.156, 0.144, 5.0, 480.4},  {"G2", 0.162, 0.146, 0.0, 688.2},
                       {"G3", 0.158, 0.167, 5.0, 461.8},   {"AM", 0.131, 0.260, 5.0, 557.1},  {"SM", 0.080, 0.359, 15.0, 539.5},
                       {"ST", 0.201, 0.262, 5.0, 171.8},   {"BF", 0.109, 0.341, 0.0, 375.7},  {"RF", 0.084, 0.346, 5.0, 778.0},
                       {"SA", 0.579, 0.040, 0.0, 103.9},   {"IL", 0.100, 0.090, 7.0, 425.0},  {"PM", 0.137, 0.183, 8.0, 735.0}};

TEST(SeatedModel, SegmentsJointsAndCoordinates) {
  const Model& m = seated();
  EXPECT_EQ(m.bodies.size(), 17u);  // 16 segments + ground
  for (const char* b : {"head_neck", "arm_r", "arm_l", "thorax", "lumbar1", "lumbar2", "lumbar3", "lumbar4", "lumbar5", "pelvis",
                        "femur_r", "femur_l", "tibia_r", "tibia_l", "patella_r", "patella_l"})
    EXPECT_GE(m.find_body(b), 0) << b;
  std::vector<std::string> free;
  for (int c : m.free_coordinates()) free.push_back(m.coordinates[c].name);
  EXPECT_EQ(free, (std::vector<std::string>{"pelvic_pitch", "L5_S1_flexion", "L5_S1_lateral_bending", "L5_S1_axial_rotation"}));
  for (const char* c : {"femur_angle_r", "femur_angle_l", "knee_flexion_r", "knee_flexion_l"}) {
    const Coordinate& co = m.coordinates[m.find_coordinate(c)];
    EXPECT_TRUE(co.locked) << c;
    EXPECT_NEAR(co.default_value, 64.0 * kDeg, 1e-12) << c;
  }
  EXPECT_EQ(m.couplers.size(), 15u);
  EXPECT_GT(m.total_mass(), 65.0);
  EXPECT_LT(m.total_mass(), 90.0);
  EXPECT_GE(m.find_frame("/bodyset/arm_r/hand_load_point"), 0);
  EXPECT_GE(m.find_frame("/bodyset/arm_l/hand_load_point"), 0);
}

// The model file is the reference study's model: every Table 1 value as printed, Fmax included.
TEST(SeatedModel, MuscleParametersAreTable1AsPrinted) {
  const Model& m = seated();
  ASSERT_EQ(m.muscles.size(), 36u);
  for (const Row& r : kTable1)
    for (const char* side : {"_r", "_l"}) {
      const int i = m.find_muscle(std::string(r.name) + side);
      ASSERT_GE(i, 0) << r.name << side;
      const Muscle& mu = m.muscles[i];
      EXPECT_DOUBLE_EQ(mu.optimal_fiber_length, r.l0) << mu.name;
      EXPECT_DOUBLE_EQ(mu.tendon_slack_length, r.lst) << mu.name;
      EXPECT_NEAR(mu.pennation_angle_at_optimal, r.alpha_deg * kDeg, 1e-10) << mu.name;
      EXPECT_DOUBLE_EQ(mu.max_isometric_force, r.fmax) << mu.name;
      EXPECT_EQ(mu.type, "RigidTendonMuscle");
      // The generic Delp (1990) active force-length curve.
      EXPECT_NEAR(mu.active_force_length->value(1.045), 0.993333, 1e-9);
    }
}

// The literature strength profile, as models/seated_trunk_hip.md lists it: per segment the
// specific tension the fits found (N/cm^2; Table 1's in brackets) and the tendon slack length change.
struct LiteratureRow {
  const char* name;
  double tendon_change, specific_tension, table1_tension;
};
const LiteratureRow kLiterature[] = {
    {"G1", 0.0275, 57.5, 32}, {"G2", 0.0275, 57.5, 32}, {"G3", 0.0275, 57.5, 32}, {"AM", 0, 57.5, 32},
    {"SM", 0, 57.5, 32},      {"ST", 0, 57.5, 32},      {"BF", 0, 57.5, 32},      {"IL", -0.015, 51.5, 50},
    {"PM", -0.015, 51.5, 50}, {"ES", 0, 72.0, 57.6},    {"LD1", 0, 72.0, 57.6},   {"LD2", 0, 72.0, 57.6},
    {"QL", 0, 72.0, 57.6},    {"RA", 0, 30.0, 22},      {"EO", 0, 30.0, 22},      {"IO", 0, 30.0, 22}};

TEST(SeatedModel, LiteratureProfileScalesTheListedGroupsOnly) {
  const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/literature_strength.toml");
  ASSERT_EQ(study.subject.strength_profile, StrengthProfile::Literature);
  Model m = seated();
  apply_strength_profile(m, study);
  int changed = 0;
  for (const Row& r : kTable1)
    for (const char* side : {"_r", "_l"}) {
      const Muscle& mu = m.muscles[m.find_muscle(std::string(r.name) + side)];
      double lst = r.lst, fmax = r.fmax;
      for (const LiteratureRow& d : kLiterature)
        if (std::string(d.name) == r.name) {
          lst += d.tendon_change;
          fmax *= d.specific_tension / d.table1_tension;
          ++changed;
        }
      EXPECT_NEAR(mu.tendon_slack_length, lst, 1e-15) << mu.name;
      EXPECT_NEAR(mu.max_isometric_force, fmax, 1e-9) << mu.name;
      EXPECT_DOUBLE_EQ(mu.optimal_fiber_length, r.l0) << mu.name;  // fibre lengths stay Table 1's
    }
  EXPECT_EQ(changed, 32);  // RF and SA keep Delp's Fmax
  // The seed profile changes nothing.
  StudyDefinition seed = study;
  seed.subject.strength_profile = StrengthProfile::Seed;
  Model same = seated();
  apply_strength_profile(same, seed);
  for (std::size_t k = 0; k < same.muscles.size(); ++k)
    EXPECT_EQ(same.muscles[k].max_isometric_force, seated().muscles[k].max_isometric_force);
}

// Ratios of White & Panjabi's ranges: flexion /17, lateral bend /3, axial /1.
TEST(SeatedModel, LumbarRhythm) {
  const Model& m = seated();
  const Eigen::MatrixXd C = coupler_jacobian(m, m.default_coordinates());
  const struct {
    const char* level;
    double f, l, a;
  } ranges[] = {{"T12_L1", 12, 8, 2}, {"L1_L2", 12, 6, 2}, {"L2_L3", 14, 6, 2}, {"L3_L4", 15, 8, 2}, {"L4_L5", 16, 6, 2}};
  const int f = m.find_coordinate("L5_S1_flexion"), l = m.find_coordinate("L5_S1_lateral_bending"),
            a = m.find_coordinate("L5_S1_axial_rotation");
  for (const auto& r : ranges) {
    const std::string L = r.level;
    EXPECT_NEAR(C(m.find_coordinate(L + "_flexion"), f), r.f / 17.0, 1e-12) << L;
    EXPECT_NEAR(C(m.find_coordinate(L + "_lateral_bending"), l), r.l / 3.0, 1e-12) << L;
    EXPECT_NEAR(C(m.find_coordinate(L + "_axial_rotation"), a), r.a / 1.0, 1e-12) << L;
  }
}

// Nominal posture: thorax upright; signs as the reference study defines them.
TEST(SeatedModel, NominalPostureAndSigns) {
  const Model& m = seated();
  KinematicsWorkspace d = make_kinematics_workspace(m);
  compute_kinematics(m, d);
  const int thorax = m.find_body("thorax"), head = m.find_body("head_neck"), pelvis = m.find_body("pelvis");
  EXPECT_TRUE(d.body_in_ground[thorax].R.isApprox(Mat3::Identity(), 1e-12));
  const Vec3 head0 = d.body_in_ground[head].p, l5s1 = d.body_in_ground[m.find_body("lumbar5")].p;
  EXPECT_GT(head0.y(), l5s1.y() + 0.4);  // head well above the lumbosacral joint
  auto moved = [&](const char* coord, double deg, int body) {
    set_coordinates(m, d, {{m.find_coordinate(coord), deg * kDeg}});
    compute_kinematics(m, d);
    return d.body_in_ground[body];
  };
  EXPECT_GT(moved("pelvic_pitch", 10, thorax).p.x(), d.body_in_ground[thorax].p.x() - 1.0);  // runs
  const Vec3 thorax_tilted = moved("pelvic_pitch", 10, thorax).p;
  set_coordinates(m, d, {});
  compute_kinematics(m, d);
  EXPECT_GT(thorax_tilted.x(), d.body_in_ground[thorax].p.x());                // anterior pelvic pitch: trunk forward
  EXPECT_GT(moved("L5_S1_flexion", 5, head).p.x(), head0.x() + 0.05);          // flexion: forward
  EXPECT_GT(moved("L5_S1_lateral_bending", 2, head).p.z(), head0.z() + 0.02);  // right bend: towards +z
  const Transform tw = moved("L5_S1_axial_rotation", 5, thorax);
  EXPECT_LT(tw.R.col(0).z(), -0.05);  // counter-clockwise from above: anterior axis turns to -z
  // Hip flexion = femur angle + pelvic pitch: the femur relative to the pelvis.
  const Transform p = moved("pelvic_pitch", 10, pelvis);
  const Mat3 rel = p.R.transpose() * d.body_in_ground[m.find_body("femur_r")].R;
  EXPECT_NEAR(std::atan2(rel(1, 0), rel(0, 0)), 74.0 * kDeg, 1e-12);
  // Total lumbar flexion = L5-S1 flexion x 86/17.
  const Transform t = moved("L5_S1_flexion", 2, thorax);
  EXPECT_NEAR(std::atan2(-t.R(1, 0), t.R(0, 0)), 2.0 * kDeg * 86.0 / 17.0, 1e-12);
}

// Modelling assumptions of the generator, and the sign of every moment arm.
TEST(SeatedModel, OptimalLengthsAndMomentArmSigns) {
  const Model& m = seated();
  PoseWorkspace ws = make_pose_workspace(m);
  evaluate_pose(m, ws);
  auto state = [&](const std::string& n) {
    return musculotendon_state(m.muscles[m.find_muscle(n)], ws.geometry.length[m.find_muscle(n)]);
  };
  for (const char* n : {"EO_r", "IO_r", "EO_l", "IO_l"}) EXPECT_NEAR(state(n).normalized_fiber_length, 1.0, 1e-9) << n;
  auto r = [&](const std::string& n, const char* coord) {
    const auto j = std::find(ws.free.begin(), ws.free.end(), m.find_coordinate(coord)) - ws.free.begin();
    return ws.moment_arm_generalized(m.find_muscle(n), j);
  };
  for (const char* side : {"_r", "_l"}) {
    const std::string s = side;
    for (const char* ext : {"ES", "LD1", "LD2", "QL"}) EXPECT_LT(r(ext + s, "L5_S1_flexion"), 0.0) << ext << s;
    for (const char* flx : {"RA", "EO", "IO", "PM"}) EXPECT_GT(r(flx + s, "L5_S1_flexion"), 0.0) << flx << s;
    for (const char* ext : {"G1", "G2", "G3", "AM", "SM", "ST", "BF"}) EXPECT_LT(r(ext + s, "pelvic_pitch"), 0.0) << ext << s;
    for (const char* flx : {"RF", "SA", "IL", "PM"}) EXPECT_GT(r(flx + s, "pelvic_pitch"), 0.0) << flx << s;
    const double sign = s == "_r" ? 1.0 : -1.0;  // a right muscle bends to the right (positive)
    for (const char* lat : {"ES", "QL", "EO", "IO", "LD1"})
      EXPECT_GT(sign * r(lat + s, "L5_S1_lateral_bending"), 0.0) << lat << s;
  }
  // Mirror symmetry: equal lengths and flexion moment arms, opposite lateral ones.
  for (const Row& row : kTable1) {
    const std::string R = std::string(row.name) + "_r", L = std::string(row.name) + "_l";
    EXPECT_NEAR(ws.geometry.length[m.find_muscle(R)], ws.geometry.length[m.find_muscle(L)], 1e-9) << row.name;
    EXPECT_NEAR(r(R, "L5_S1_flexion"), r(L, "L5_S1_flexion"), 1e-9) << row.name;
    EXPECT_NEAR(r(R, "pelvic_pitch"), r(L, "pelvic_pitch"), 1e-9) << row.name;
    EXPECT_NEAR(r(R, "L5_S1_lateral_bending"), -r(L, "L5_S1_lateral_bending"), 1e-9) << row.name;
    EXPECT_NEAR(r(R, "L5_S1_axial_rotation"), -r(L, "L5_S1_axial_rotation"), 1e-9) << row.name;
  }
  {  // ES works on the ascending limb of its force-length curve, its fibres lengthening with flexion,
     // and passes its optimum only in deep flexion (the generator's operating point; in the seated
     // posture the lumbar spine is already flexed by the pelvic tilt; models/seated_trunk_hip.md).
    const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
    const SeatedConfiguration config = make_study_setup(m, study).configuration;
    double previous = 0;
    for (double pitch : {-25.0, 0.0, 25.0, 55.0}) {
      PoseWorkspace at = make_pose_workspace(m);
      apply_posture(m, config, pitch * kDeg, 0.0, at.kin.q);
      evaluate_pose(m, at);
      const int i = m.find_muscle("ES_r");
      const double l = musculotendon_state(m.muscles[i], at.geometry.length[i]).normalized_fiber_length;
      EXPECT_GT(l, previous) << pitch;
      EXPECT_LT(l, pitch < 30 ? 1.0 : 1.1) << pitch;
      previous = l;
    }
  }
  // Gravity at the nominal posture: no lateral or axial moment (the model is symmetric).
  for (const char* c : {"L5_S1_lateral_bending", "L5_S1_axial_rotation"}) {
    const auto j = std::find(ws.free.begin(), ws.free.end(), m.find_coordinate(c)) - ws.free.begin();
    EXPECT_NEAR(ws.gravity_generalized[j], 0.0, 1e-9) << c;
  }
}

// ES's operating point is its source fascicles': with the spine at its neutral (every lumbar angle
// zero, as the source's neutral posture), its normalised fibre length equals the Fmax-weighted mean
// of the Pose2Sim longissimus (LTpT_*) and iliocostalis (IL_R*) fascicles of one side, each with its
// own parameters, at that model's neutral posture (every free angle 0).
TEST(SeatedModel, ErectorSpinaeOperatesWhereItsSourceFasciclesDo) {
  TRUNKFES_REQUIRE_REFERENCE("Model_Pose2Sim_muscles_flex.osim");
  const Model src = read_osim_file((test::reference_models_dir() / "Model_Pose2Sim_muscles_flex.osim").string());
  PoseWorkspace s = make_pose_workspace(src);
  s.kin.q.assign(src.coordinates.size(), 0.0);
  apply_couplers(src, s.kin.q);
  evaluate_pose(src, s);
  double sum = 0, weight = 0;
  int n = 0;
  for (std::size_t i = 0; i < src.muscles.size(); ++i) {
    const std::string& name = src.muscles[i].name;
    if ((name.rfind("LTpT_", 0) == 0 || name.rfind("IL_R", 0) == 0) && name.substr(name.size() - 2) == "_r") {
      sum +=
          src.muscles[i].max_isometric_force * musculotendon_state(src.muscles[i], s.geometry.length[i]).normalized_fiber_length;
      weight += src.muscles[i].max_isometric_force;
      ++n;
    }
  }
  ASSERT_GT(n, 20);
  const Model& m = seated();
  PoseWorkspace at = make_pose_workspace(m);
  at.kin.q = m.default_coordinates();
  evaluate_pose(m, at);
  for (const char* es : {"ES_r", "ES_l"}) {
    const int i = m.find_muscle(es);
    EXPECT_NEAR(musculotendon_state(m.muscles[i], at.geometry.length[i]).normalized_fiber_length, sum / weight, 1e-9) << es;
  }
}

// The committed model is what the generator writes from the reference models.
TEST(SeatedModel, GeneratorReproducesTheCommittedFile) {
  TRUNKFES_REQUIRE_REFERENCE("Model_Pose2Sim_muscles_flex.osim");
  const auto out = std::filesystem::temp_directory_path() / ("seated_regenerated_" + std::to_string(::getpid()) + ".osim");
  const std::string cmd =
      std::string(TRUNKFES_GENERATOR) + " " + test::reference_models_dir().string() + " " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_TRUE(slurp(out) == slurp(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim"))
      << "models/seated_trunk_hip.osim is stale: rerun tools/make_seated_model";
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace trunkfes
