// The .osim writer: a model written and read back gives the same lengths,
// moment arms and gravity forces (to 1e-9) at the default pose and at random
// poses, and writing the read-back model gives the same text (a fixed point).
// Round-trips the built-in model, the toy and the three reference models
// (skipped without ../shared).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include <trunkfes/io/osim_writer.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct RoundTrip {
  int poses = 0;
  double worst_length = 0, worst_moment_arm = 0, worst_gravity = 0;
};

// Same words; words that are numbers may differ by 1e-14 (relative to max(1, |x|)).
bool same_up_to_rounding(const std::string& a, const std::string& b) {
  if (a == b) return true;
  auto words = [](std::string s) {
    for (char& c : s)
      if (c == '<' || c == '>') c = ' ';
    std::istringstream in(s);
    std::vector<std::string> w;
    for (std::string t; in >> t;) w.push_back(t);
    return w;
  };
  const auto wa = words(a), wb = words(b);
  if (wa.size() != wb.size()) return false;
  for (std::size_t i = 0; i < wa.size(); ++i) {
    if (wa[i] == wb[i]) continue;
    char* ea = nullptr;
    char* eb = nullptr;
    const double x = std::strtod(wa[i].c_str(), &ea), y = std::strtod(wb[i].c_str(), &eb);
    if (*ea || *eb || std::abs(x - y) > 1e-14 * std::max(1.0, std::abs(x))) return false;
  }
  return true;
}

RoundTrip expect_round_trip(const Model& a) {
  const std::string text = osim_text(a, "round-trip test");
  const Model b = read_osim_string(text, a.name + " (written)");
  {  // Writing the read-back model gives the same file; numbers within 1e-14 (Euler angles go
     // through a rotation matrix and may move by an ulp).
    std::istringstream x(text), y(osim_text(b, "round-trip test"));
    std::string lx, ly;
    int line = 0, differing = 0;
    while (std::getline(x, lx) && std::getline(y, ly)) {
      ++line;
      if (!same_up_to_rounding(lx, ly) && differing++ < 3)
        ADD_FAILURE() << "line " << line << ": '" << lx << "' became '" << ly << "'";
    }
    EXPECT_EQ(differing, 0);
  }
  EXPECT_EQ(a.bodies.size(), b.bodies.size());
  EXPECT_EQ(a.joints.size(), b.joints.size());
  EXPECT_EQ(a.couplers.size(), b.couplers.size());
  EXPECT_EQ(a.wrap_objects.size(), b.wrap_objects.size());
  EXPECT_EQ(a.frames.size(), b.frames.size());
  EXPECT_NEAR(a.total_mass(), b.total_mass(), 1e-12);
  // Coordinates and muscles by name (the writer may order joints differently).
  std::vector<int> coord(a.coordinates.size()), muscle(a.muscles.size());
  for (std::size_t k = 0; k < a.coordinates.size(); ++k) {
    coord[k] = b.find_coordinate(a.coordinates[k].name);
    EXPECT_GE(coord[k], 0) << a.coordinates[k].name;
    if (coord[k] < 0) return {};
    EXPECT_EQ(a.coordinates[k].is_free(), b.coordinates[coord[k]].is_free()) << a.coordinates[k].name;
  }
  for (std::size_t i = 0; i < a.muscles.size(); ++i) {
    muscle[i] = b.find_muscle(a.muscles[i].name);
    EXPECT_GE(muscle[i], 0) << a.muscles[i].name;
    if (muscle[i] < 0) return {};
    EXPECT_EQ(a.muscles[i].type, b.muscles[muscle[i]].type);
  }
  PoseWorkspace wa = make_pose_workspace(a), wb = make_pose_workspace(b);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RoundTrip r;
  for (int pose = 0; pose < 25; ++pose) {
    std::vector<double> q = a.default_coordinates();
    if (pose > 0)
      for (std::size_t k = 0; k < q.size(); ++k) {
        const Coordinate& c = a.coordinates[k];
        if (!c.is_free()) continue;
        const double lo = std::max(c.range_min, -1.0), hi = std::min(c.range_max, 1.0);
        q[k] = lo + (hi - lo) * u(rng);
      }
    apply_couplers(a, q);
    wa.kin.q = q;
    wb.kin.q.assign(b.coordinates.size(), 0.0);
    for (std::size_t k = 0; k < q.size(); ++k) wb.kin.q[coord[k]] = q[k];
    apply_couplers(b, wb.kin.q);
    evaluate_pose(a, wa);
    evaluate_pose(b, wb);
    ++r.poses;
    for (std::size_t i = 0; i < a.muscles.size(); ++i) {
      r.worst_length = std::max(r.worst_length, std::abs(wa.geometry.length[i] - wb.geometry.length[muscle[i]]));
      for (std::size_t k = 0; k < q.size(); ++k)
        r.worst_moment_arm =
            std::max(r.worst_moment_arm, std::abs(wa.geometry.moment_arm(i, k) - wb.geometry.moment_arm(muscle[i], coord[k])));
    }
    for (std::size_t k = 0; k < q.size(); ++k)
      r.worst_gravity = std::max(r.worst_gravity, std::abs(wa.gravity_joint_level[k] - wb.gravity_joint_level[coord[k]]) /
                                                      std::max(1.0, std::abs(wa.gravity_joint_level[k])));
  }
  EXPECT_LE(r.worst_length, 1e-9);
  EXPECT_LE(r.worst_moment_arm, 1e-9);
  EXPECT_LE(r.worst_gravity, 1e-9);
  std::cout << a.name << ": " << r.poses << " poses, " << a.muscles.size() << " muscles: worst length " << r.worst_length
            << " m, moment arm " << r.worst_moment_arm << " m, gravity " << r.worst_gravity << " (relative)\n";
  return r;
}

TEST(OsimWriter, BuiltInModelRoundTrips) {
  expect_round_trip(read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim"));
}

TEST(OsimWriter, ToyWithEveryElementKindRoundTrips) {
  expect_round_trip(read_osim_file(test::test_data("toy_leg.osim").string()));
}

// A moving path point on an offset frame (rotated and shifted) keeps its frame through the writer.
TEST(OsimWriter, MovingPointOnAnOffsetFrameRoundTrips) {
  std::string text = test::read_text(test::test_data("toy_leg.osim"));
  const std::string body = "<Body name=\"shank\">";
  ASSERT_NE(text.find(body), std::string::npos);
  text.insert(text.find(body) + body.size(),
              "<components><PhysicalOffsetFrame name=\"tuberosity\"><socket_parent>..</socket_parent>"
              "<translation>0.01 -0.02 0.003</translation><orientation>0.1 0.2 0.3</orientation>"
              "</PhysicalOffsetFrame></components>");
  const std::string point =
      "<MovingPathPoint name=\"quad-P2\">\n\t\t\t\t\t\t\t\t\t<socket_parent_frame>/bodyset/shank</socket_parent_frame>";
  ASSERT_NE(text.find(point), std::string::npos);
  text.replace(text.find(point), point.size(),
               "<MovingPathPoint name=\"quad-P2\"><socket_parent_frame>/bodyset/shank/tuberosity</socket_parent_frame>");
  const Model m = read_osim_string(text, "toy with an offset moving point");
  const PathPoint& p = m.muscles[m.find_muscle("quad")].points[1];
  ASSERT_EQ(p.kind, PathPointKind::Moving);
  ASSERT_FALSE(p.frame.R.isIdentity());
  expect_round_trip(m);
  const Model back = read_osim_string(osim_text(m, "test"), "written");
  const PathPoint& q = back.muscles[back.find_muscle("quad")].points[1];
  EXPECT_LT((q.frame.R - p.frame.R).norm(), 1e-15);
  EXPECT_LT((q.frame.p - p.frame.p).norm(), 1e-15);
}

class ReferenceRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(ReferenceRoundTrip, SameLengthsMomentArmsAndGravity) {
  TRUNKFES_REQUIRE_REFERENCE(GetParam());
  expect_round_trip(read_osim_file((test::reference_models_dir() / GetParam()).string()));
}

INSTANTIATE_TEST_SUITE_P(Models, ReferenceRoundTrip,
                         ::testing::Values("gait2392_thelen2003muscle.osim", "Rajagopal2016.osim",
                                           "Model_Pose2Sim_muscles_flex.osim"));

// What OpenSim reads from the written file must be what trunkfes computes: every RigidTendonMuscle
// carries a zero passive force-length curve (trunkfes has no passive fibre force; OpenSim's
// default curve is not zero), and no orientation is written as "-0" or as round-off dust.
TEST(OsimWriter, WritesWhatOpenSimMustReadAsTrunkfesDoes) {
  const Model m = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
  const std::string text = osim_text(m, "test", "Some publication.");
  EXPECT_NE(text.find("<publications>Some publication.</publications>"), std::string::npos);
  int muscles = 0;
  for (std::size_t at = text.find("<RigidTendonMuscle "); at != std::string::npos;
       at = text.find("<RigidTendonMuscle ", at + 1)) {
    const std::string element = text.substr(at, text.find("</RigidTendonMuscle>", at) - at);
    const std::size_t passive = element.find("<passive_force_length_curve>");
    ASSERT_NE(passive, std::string::npos) << element.substr(0, 60);
    const std::string curve = element.substr(passive, element.find("</passive_force_length_curve>") - passive);
    EXPECT_NE(curve.find("<Constant name=\"function\">"), std::string::npos) << curve;
    EXPECT_NE(curve.find("<value>0</value>"), std::string::npos) << curve;
    ++muscles;
  }
  EXPECT_EQ(muscles, static_cast<int>(m.muscles.size()));
  std::istringstream lines(text);
  int orientations = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("<orientation>") == std::string::npos && line.find("<xyz_body_rotation>") == std::string::npos) continue;
    ++orientations;
    const std::string values = line.substr(line.find('>') + 1, line.rfind('<') - line.find('>') - 1);
    std::istringstream in(values);
    for (std::string w; in >> w;) {
      EXPECT_NE(w, "-0") << line;
      EXPECT_FALSE(std::abs(std::stod(w)) < 1e-15 && w != "0") << line;
    }
  }
  EXPECT_GT(orientations, 40);
}

TEST(OsimWriter, UnwritablePathFailsNamingIt) {
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  try {
    write_osim_file(m, "/proc/trunkfes_cannot_write/model.osim", "test");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/trunkfes_cannot_write"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trunkfes
