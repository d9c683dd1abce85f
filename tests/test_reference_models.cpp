// The three OpenSim 4 reference models: counts checked against an independent
// scan of the file text, lengths finite at the default pose, joint-level moment
// arms of the coupled spine. Skipped when ../shared is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct Expected {
  int bodies = 0, coordinates = 0, muscles = 0;
  double mass = 0.0;
};

// Independent of the reader: counts tags and sums <mass> with regexes,
// ignoring the <defaults> block that holds templates, not model components.
Expected scan_file(const std::filesystem::path& p, const std::string& muscle_tag) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const auto d0 = s.find("<defaults>"), d1 = s.find("</defaults>");
  if (d0 != std::string::npos && d1 != std::string::npos) s.erase(d0, d1 - d0);
  Expected e;
  auto count = [&](const std::string& pat) {
    std::regex re(pat);
    return static_cast<int>(std::distance(std::sregex_iterator(s.begin(), s.end(), re), std::sregex_iterator()));
  };
  e.bodies = count("<Body name=") + 1;  // + ground
  e.coordinates = count("<Coordinate name=");
  e.muscles = count("<" + muscle_tag + " name=");
  std::regex mass("<mass>([^<]*)</mass>");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), mass); it != std::sregex_iterator(); ++it)
    e.mass += std::stod((*it)[1]);
  return e;
}

struct Case {
  const char* file;
  const char* muscle_tag;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

const Case kCases[] = {{"gait2392_thelen2003muscle.osim", "Thelen2003Muscle"},
                       {"Rajagopal2016.osim", "Millard2012EquilibriumMuscle"},
                       {"Model_Pose2Sim_muscles_flex.osim", "DeGrooteFregly2016Muscle"}};

class ReferenceModel : public ::testing::TestWithParam<Case> {};

TEST_P(ReferenceModel, CountsAndMassMatchTheFile) {
  TRUNKFES_REQUIRE_REFERENCE(GetParam().file);
  const auto path = test::reference_models_dir() / GetParam().file;
  const Model m = read_osim_file(path.string());
  const Expected e = scan_file(path, GetParam().muscle_tag);
  EXPECT_EQ(static_cast<int>(m.bodies.size()), e.bodies);
  EXPECT_EQ(static_cast<int>(m.coordinates.size()), e.coordinates);
  EXPECT_EQ(static_cast<int>(m.muscles.size()), e.muscles);
  EXPECT_NEAR(m.total_mass(), e.mass, 1e-9);
  EXPECT_EQ(m.joints.size() + 1, m.bodies.size());
}

TEST_P(ReferenceModel, DefaultPoseLengthsFinitePositive) {
  TRUNKFES_REQUIRE_REFERENCE(GetParam().file);
  const Model m = read_osim_file((test::reference_models_dir() / GetParam().file).string());
  PoseWorkspace ws = make_pose_workspace(m);
  evaluate_pose(m, ws);
  for (std::size_t i = 0; i < m.muscles.size(); ++i) {
    EXPECT_TRUE(std::isfinite(ws.geometry.length[i]) && ws.geometry.length[i] > 0.0) << m.muscles[i].name;
    EXPECT_LT(ws.geometry.length[i], 2.0) << m.muscles[i].name;  // no muscle path is 2 m long
  }
  EXPECT_TRUE(ws.moment_arm_generalized.allFinite());
  EXPECT_TRUE(ws.gravity_generalized.allFinite());
}

// The continuity and finite-difference moment-arm sweeps run on these models and on the
// committed ones in test_muscle_geometry.cpp.

INSTANTIATE_TEST_SUITE_P(Models, ReferenceModel, ::testing::ValuesIn(kCases), [](const auto& info) {
  std::string n = info.param.file;
  return n.substr(0, n.find_first_of("_.0123456789"));
});

TEST(ReferenceModels, OldFormatIsRejectedClearly) {
  TRUNKFES_REQUIRE_REFERENCE("Christophy2012_axialRotationUpd_skeletonOnly.osim");
  try {
    read_osim_file((test::reference_models_dir() / "Christophy2012_axialRotationUpd_skeletonOnly.osim").string());
    FAIL() << "expected an error";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("20101"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 2);
  }
}

}  // namespace
}  // namespace trunkfes

namespace trunkfes {
namespace {

// Joint-level moment arms (each coordinate moved alone, couplers not applied)
// against central differences, on a model whose lumbar joints are coupled.
TEST(ReferenceModels, JointLevelMomentArmsOfCoupledSpine) {
  TRUNKFES_REQUIRE_REFERENCE("Model_Pose2Sim_muscles_flex.osim");
  const Model m = read_osim_file((test::reference_models_dir() / "Model_Pose2Sim_muscles_flex.osim").string());
  MuscleGeometryWorkspace g = make_muscle_geometry_workspace(m), gp = g, gm = g;
  KinematicsWorkspace k = make_kinematics_workspace(m), kp = k, km = k;
  k.q[m.find_coordinate("L5_S1_Flex_Ext")] = 0.2;
  k.q[m.find_coordinate("L5_S1_Lat_Bending")] = 0.05;
  apply_couplers(m, k.q);
  compute_kinematics(m, k);
  compute_muscle_geometry(m, k, g);
  const double h = 1e-6;
  int compared = 0;
  for (const char* name : {"L5_S1_Flex_Ext", "L4_L5_Flex_Ext", "L1_T12_Flex_Ext", "L3_L4_Lat_Bending", "L2_L3_axial_rotation"}) {
    const int c = m.find_coordinate(name);
    ASSERT_GE(c, 0) << name;
    kp.q = k.q;
    km.q = k.q;
    kp.q[c] += h;
    km.q[c] -= h;
    compute_kinematics(m, kp, KinematicsLevel::Poses);
    compute_kinematics(m, km, KinematicsLevel::Poses);
    compute_muscle_geometry(m, kp, gp, GeometryLevel::Lengths);
    compute_muscle_geometry(m, km, gm, GeometryLevel::Lengths);
    for (std::size_t i = 0; i < m.muscles.size(); ++i) {
      if (gp.paths[i].wrap_active != gm.paths[i].wrap_active) continue;
      EXPECT_NEAR(g.moment_arm(static_cast<Eigen::Index>(i), c), -(gp.length[i] - gm.length[i]) / (2 * h), 1e-6)
          << m.muscles[i].name << " about " << name;
      ++compared;
    }
  }
  EXPECT_GT(compared, 4 * 318);
}

}  // namespace
}  // namespace trunkfes
