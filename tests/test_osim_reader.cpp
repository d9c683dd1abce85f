// The .osim reader: what it reads from a small hand-made model, and clear
// errors (file, line, element, name) for malformed or unsupported input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

std::string toy_text() {
  std::ifstream in(test::test_data("toy_leg.osim"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(OsimReader, ReadsTheToyModel) {
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  EXPECT_EQ(m.name, "toy_leg");
  EXPECT_EQ(m.bodies.size(), 6u);
  EXPECT_EQ(m.joints.size(), 5u);
  EXPECT_EQ(m.coordinates.size(), 8u);
  EXPECT_EQ(m.muscles.size(), 4u);
  EXPECT_EQ(m.couplers.size(), 2u);
  EXPECT_DOUBLE_EQ(m.total_mass(), 63.5);
  EXPECT_TRUE(m.coordinates[m.find_coordinate("pelvis_ty")].locked);
  EXPECT_EQ(m.coordinates[m.find_coordinate("pelvis_ty")].motion_type, MotionType::Translational);
  EXPECT_EQ(m.free_coordinates().size(), 5u);
  // A path point in an offset frame (translated, rotated 90 deg about z) on the pelvis.
  const Muscle& flexor = m.muscles[m.find_muscle("hip_flexor")];
  EXPECT_TRUE(flexor.points[0].frame.apply(flexor.points[0].location).isApprox(Vec3(0.01, 0.07, 0.03), 1e-12));
  EXPECT_NEAR(flexor.active_force_length->value(1.0 + 1.5 * 0.2), DeGrooteFreglyActiveForceLength(1.0).value(1.2), 1e-14);
  const Muscle& ham = m.muscles[m.find_muscle("hamstring")];
  EXPECT_EQ(ham.points[1].kind, PathPointKind::Conditional);
  EXPECT_DOUBLE_EQ(ham.points[1].range_min, -2.0);
  EXPECT_EQ(ham.wraps.size(), 1u);
  const WrapObject& roller = m.wrap_objects[ham.wraps[0].wrap_object];
  EXPECT_EQ(roller.quadrant_axis, 0);
  EXPECT_EQ(roller.quadrant_sign, -1);
  EXPECT_DOUBLE_EQ(ham.active_force_length->value(1.0 + std::sqrt(0.5)), std::exp(-1.0));
  const Muscle& quad = m.muscles[m.find_muscle("quad")];
  EXPECT_EQ(quad.points[1].kind, PathPointKind::Moving);
  EXPECT_EQ(quad.points[1].functions[2], nullptr);
  EXPECT_DOUBLE_EQ(quad.points[1].location.z(), 0.001);
  EXPECT_EQ(m.muscles[m.find_muscle("back_extensor")].type, "Delp1990Muscle_Deprecated");
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("CoordinateActuator (1)"), std::string::npos);
  EXPECT_NE(m.warnings[0].find("MarkerSet (1)"), std::string::npos);
  // The knee translates along its spline while it rotates.
  KinematicsWorkspace d = make_kinematics_workspace(m);
  d.q[m.find_coordinate("knee_angle")] = -1.0;
  d.q[m.find_coordinate("hip_flexion")] = 0.0;
  compute_kinematics(m, d);
  const Vec3 knee_origin = d.body_in_ground[m.find_body("shank")].p - d.body_in_ground[m.find_body("thigh")].p;
  EXPECT_NEAR(knee_origin.y(), -0.41, 1e-12);
}

struct BadCase {
  const char* what;
  const char* from;
  const char* to;
  const char* expect_in_message;
  const char* line_of;          // text whose line the error must name ("" = no line check)
  const char* from2 = nullptr;  // optional second replacement (closing tags)
  const char* to2 = nullptr;
};
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.what; }

const BadCase kBadCases[] = {
    {"old version", "Version=\"40000\"", "Version=\"20101\"", "older than OpenSim 4", "<OpenSimDocument"},
    {"no version", "Version=\"40000\"", "", "no Version attribute", "<OpenSimDocument"},
    {"unsupported joint", "<PinJoint name=\"hip\">", "<EllipsoidJoint name=\"hip\">", "unsupported joint type",
     "<EllipsoidJoint name=\"hip\">", "</PinJoint>", "</EllipsoidJoint>"},
    {"NaN location", "<location>-0.1 -0.1 0.07</location>", "<location>nan -0.1 0.07</location>", "not a finite number",
     "<location>nan"},
    {"words in a number", "<mass>8</mass>", "<mass>eight</mass>", "expected numbers", "<mass>eight"},
    {"unknown wrap object", "<wrap_object>knee_roller</wrap_object>", "<wrap_object>kneecap</wrap_object>",
     "unknown wrap object 'kneecap'", "<wrap_object>kneecap"},
    {"unknown coupler coordinate", "<dependent_coordinate_name>thoracic_flexion</dependent_coordinate_name>",
     "<dependent_coordinate_name>thoracic_flex</dependent_coordinate_name>", "unknown coordinate 'thoracic_flex'",
     "<dependent_coordinate_name>thoracic_flex<"},
    {"unsupported force", "<CoordinateActuator name=\"hip_motor\">", "<CoordinateLimitForce name=\"hip_motor\">",
     "unsupported force element", "<CoordinateLimitForce", "</CoordinateActuator>", "</CoordinateLimitForce>"},
    {"unsupported function", "<SimmSpline><x> -2.0 -1.0 0 0.1</x><y> 0.02 0.04 0.06 0.062</y></SimmSpline>",
     "<GCVSpline><x> -2.0 -1.0 0 0.1</x><y> 0.02 0.04 0.06 0.062</y></GCVSpline>", "unsupported function type", "<GCVSpline>"},
    {"missing fibre length", "<optimal_fiber_length>0.09</optimal_fiber_length>", "", "missing <optimal_fiber_length>",
     "<Millard2012EquilibriumMuscle name=\"quad\">"},
    {"duplicate body", "<Body name=\"chest\">", "<Body name=\"trunk\">", "duplicate body name",
     "<Body name=\"trunk\">\n\t\t\t\t\t<mass>12"},
    {"millimetres", "<length_units>meters</length_units>", "<length_units>millimeters</length_units>",
     "length units must be meters", "<length_units>"},
    {"enforced weld", "<CoordinateCouplerConstraint name=\"thoracic_rhythm\">", "<WeldConstraint name=\"thoracic_rhythm\">",
     "unsupported constraint", "<WeldConstraint", "</CoordinateCouplerConstraint>", "</WeldConstraint>"},
    {"unknown frame", "<socket_parent_frame>/bodyset/shank</socket_parent_frame>",
     "<socket_parent_frame>/bodyset/shin</socket_parent_frame>", "frame '/bodyset/shin'", "/bodyset/shin"},
    {"negative mass", "<mass>3.5</mass>", "<mass>-3.5</mass>", "must not be negative", "<mass>-3.5"},
    {"pennation 90 deg", "<pennation_angle_at_optimal>0.1</pennation_angle_at_optimal>",
     "<pennation_angle_at_optimal>1.6</pennation_angle_at_optimal>", "pennation angle", "<pennation_angle_at_optimal>1.6"},
    {"closed loop", "<socket_child_frame>/bodyset/chest</socket_child_frame>",
     "<socket_child_frame>/bodyset/thigh</socket_child_frame>", "child of two joints", "<UniversalJoint name"},
    {"bad quadrant", "<quadrant>-x</quadrant>", "<quadrant>left</quadrant>", "quadrant must be", "<quadrant>left"},
    {"wrap range",
     "<range>-1 "
     "-1</range>\n\t\t\t\t\t\t\t\t</PathWrap>\n\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t</PathWrapSet>\n\t\t\t\t\t</"
     "GeometryPath>\n\t\t\t\t\t<max_isometric_force>1000",
     "<range>1 "
     "7</range>\n\t\t\t\t\t\t\t\t</PathWrap>\n\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t</PathWrapSet>\n\t\t\t\t\t</"
     "GeometryPath>\n\t\t\t\t\t<max_isometric_force>1000",
     "outside 1..3", "<range>1 7"},
    {"not XML", "</OpenSimDocument>", "</OpenSimDoc>", "not well-formed XML", ""},
};

class BadModel : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadModel, ClearErrorNamingFileLineAndElement) {
  const BadCase& c = GetParam();
  std::string text = replaced(toy_text(), c.from, c.to);
  if (c.from2) text = replaced(text, c.from2, c.to2);
  try {
    read_osim_string(text, "bad.osim");
    FAIL() << c.what << ": no error";
  } catch (const ModelFileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.osim"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect_in_message), std::string::npos) << msg;
    if (*c.line_of) {
      EXPECT_EQ(e.line(), line_of(text, c.line_of)) << msg;
      EXPECT_NE(msg.find("bad.osim:" + std::to_string(e.line()) + ":"), std::string::npos) << msg;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadModel, ::testing::ValuesIn(kBadCases), [](const auto& info) {
  std::string n = info.param.what;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

// Which columns OpenSim reads as degrees under inDegrees=yes: the coordinates it makes
// Rotational (CustomJoint::constructCoordinates), not trunkfes' own motion type.
TEST(OsimReader, OpenSimReadsAsDegreesOnlyItsRotationalCoordinates) {
  Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  const int knee = m.find_coordinate("knee_flexion_r");
  ASSERT_GE(knee, 0);
  EXPECT_EQ(m.coordinates[static_cast<std::size_t>(knee)].motion_type, MotionType::Coupled);  // it also translates
  EXPECT_TRUE(opensim_reads_as_degrees(m, knee));  // but its rotation axis is the coordinate itself
  int rotational = 0;
  for (std::size_t k = 0; k < m.coordinates.size(); ++k) rotational += opensim_reads_as_degrees(m, static_cast<int>(k)) ? 1 : 0;
  EXPECT_EQ(rotational, static_cast<int>(m.coordinates.size()));  // every coordinate of the seated model is an angle
  // Driven through a function other than a slope-1 line: Coupled in OpenSim, read as is.
  Joint& j = m.joints[static_cast<std::size_t>(m.coordinates[static_cast<std::size_t>(knee)].joint)];
  for (TransformAxis& a : j.rotation)
    if (a.coordinate == knee) a.function = std::make_shared<LinearFunction>(2.0, 0.0);
  EXPECT_FALSE(opensim_reads_as_degrees(m, knee));
  // The toy leg's translations are not angles; its hinge is.
  const Model toy = read_osim_file(std::string(TRUNKFES_TEST_DATA) + "/toy_leg.osim");
  EXPECT_FALSE(opensim_reads_as_degrees(toy, toy.find_coordinate("pelvis_ty")));
  EXPECT_TRUE(opensim_reads_as_degrees(toy, toy.find_coordinate("hip_flexion")));  // a PinJoint's angle
}

TEST(OsimReader, MissingFileNamesIt) {
  try {
    read_osim_file("/nonexistent/model.osim");
    FAIL();
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model.osim"), std::string::npos);
  }
}

// Muscles a designer should not trust are named at load: the toy
// model has none; a hamstring whose path points all sit on the pelvis at one
// place (length 0, pennation 90 deg: "Warnings: 0" before), an impossible
// optimal fibre length, each a warning naming the muscle.
TEST(OsimReader, DegenerateMusclesAreWarnedAtLoad) {
  std::string text = toy_text();
  for (const auto& w : read_osim_string(text, "toy.osim").warnings) EXPECT_EQ(w.find("muscle '"), std::string::npos) << w;
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace(
      "<ConditionalPathPoint "
      "name=\"hamstring-P2\">\n\t\t\t\t\t\t\t\t\t<socket_parent_frame>/bodyset/thigh</"
      "socket_parent_frame>\n\t\t\t\t\t\t\t\t\t<location>-0.05 -0.2 0.01</location>",
      "<ConditionalPathPoint "
      "name=\"hamstring-P2\">\n\t\t\t\t\t\t\t\t\t<socket_parent_frame>/bodyset/pelvis</"
      "socket_parent_frame>\n\t\t\t\t\t\t\t\t\t<location>-0.1 -0.1 0.07</location>");
  replace("<socket_parent_frame>/bodyset/shank</socket_parent_frame>\n\t\t\t\t\t\t\t\t\t<location>-0.03 -0.05 0.0</location>",
          "<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>\n\t\t\t\t\t\t\t\t\t<location>-0.1 -0.1 0.07</location>");
  replace("<optimal_fiber_length>0.09</optimal_fiber_length>", "<optimal_fiber_length>9</optimal_fiber_length>");
  {
    const auto at = text.find("<PathWrap name=\"pathwrap\">");
    const auto end = text.find("</PathWrap>", at);
    ASSERT_NE(end, std::string::npos);
    text.erase(at, end + 11 - at);  // the hamstring's wrap: its path would otherwise be pushed by the shank's roller
  }
  const Model m = read_osim_string(text, "degenerate.osim");
  std::string all;
  for (const auto& w : m.warnings) all += w + "\n";
  EXPECT_NE(all.find("muscle 'hamstring': path points 'hamstring-P1' and 'hamstring-P2' coincide on body 'pelvis'"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("muscle 'hamstring': every path point is on body 'pelvis'"), std::string::npos) << all;
  EXPECT_NE(all.find("optimal fibre length 9.000000 m is outside any muscle's"), std::string::npos) << all;
}

// Any prefix of a valid file, and random byte damage, either loads or gives a
// ModelFileError; no other exception, no crash (the fuzz target goes further).
TEST(OsimReader, TruncatedAndDamagedFilesNeverCrash) {
  const std::string text = toy_text();
  int errors = 0, loaded = 0;
  auto attempt = [&](const std::string& t) {
    try {
      const Model m = read_osim_string(t, "damaged.osim");
      PoseWorkspace ws = make_pose_workspace(m);
      evaluate_pose(m, ws);
      ++loaded;
    } catch (const ModelFileError&) {
      ++errors;
    }
  };
  for (std::size_t k = 0; k < text.size(); k += 53) attempt(text.substr(0, k));
  std::mt19937 rng(11);
  for (int i = 0; i < 1500; ++i) {
    std::string t = text;
    for (int j = 0; j < 3; ++j) t[rng() % t.size()] = static_cast<char>("<>/=\" 0-9.ae\n"[rng() % 13]);
    attempt(t);
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(loaded, 10);
}

}  // namespace
}  // namespace trunkfes
