// The three OpenSim 4 reference models: counts checked against an independent
// scan of the file text, lengths finite and continuous along sweeps, moment
// arms equal to the derivative of length. Skipped when ../shared is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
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

// Sweeping every free coordinate through its range (inside +-pi) in small
// steps: each length changes by no more than its largest moment arm times the
// step (with margin). A jump is allowed only where the model's geometry itself
// is discontinuous, and each such place must be reported by the path: a
// conditional path point switching, a quadrant-constrained wrap forced on,
// released or sent round the other side, a finite cylinder cutting the wrap
// off at its ends, or an attachment point entering a wrap object.
bool explained_switch(const MusclePath& a, const MusclePath& b) {
  std::vector<int> pa, pb;
  for (const auto& n : a.nodes)
    if (n.point >= 0) pa.push_back(n.point);
  for (const auto& n : b.nodes)
    if (n.point >= 0) pb.push_back(n.point);
  if (pa != pb) return true;
  for (std::size_t w = 0; w < a.wrap_active.size(); ++w) {
    if (a.wrap_active[w] && b.wrap_active[w] && a.wrap_direction[w] != b.wrap_direction[w]) return true;
    if (a.wrap_active[w] == b.wrap_active[w]) continue;
    for (const MusclePath* p : {&a, &b})
      if (p->wrap_status[w] == WrapStatus::Wrapped || p->wrap_status[w] == WrapStatus::InsideRadius || p->wrap_cut_by_ends[w])
        return true;
  }
  return false;
}

TEST_P(ReferenceModel, LengthsContinuousAlongSweeps) {
  TRUNKFES_REQUIRE_REFERENCE(GetParam().file);
  const Model m = read_osim_file((test::reference_models_dir() / GetParam().file).string());
  PoseWorkspace ws = make_pose_workspace(m);
  const int steps = 200;
  int checked = 0, explained = 0;
  for (int c : ws.free) {
    const Coordinate& co = m.coordinates[c];
    const double lo = std::max(co.range_min, -M_PI), hi = std::min(co.range_max, M_PI);
    const double h = (hi - lo) / steps;
    std::vector<double> prev;
    std::vector<MusclePath> prev_paths;
    Eigen::MatrixXd prev_r;
    const auto j = std::find(ws.free.begin(), ws.free.end(), c) - ws.free.begin();
    for (int s = 0; s <= steps; ++s) {
      set_coordinates(m, ws.kin, {{c, lo + h * s}});
      evaluate_pose(m, ws);
      if (s > 0)
        for (std::size_t i = 0; i < m.muscles.size(); ++i) {
          const double r = std::max(std::abs(prev_r(static_cast<Eigen::Index>(i), j)),
                                    std::abs(ws.moment_arm_generalized(static_cast<Eigen::Index>(i), j)));
          const double jump = std::abs(ws.geometry.length[i] - prev[i]);
          ++checked;
          if (jump <= 1.5 * r * h + 2e-3 * h + 1e-9) continue;
          const bool ok = explained_switch(prev_paths[i], ws.geometry.paths[i]);
          explained += ok;
          EXPECT_TRUE(ok) << GetParam().file << ": " << m.muscles[i].name << " jumps " << jump << " m at " << co.name << " = "
                          << (lo + h * s) << " with no reported switch";
        }
      prev = ws.geometry.length;
      prev_paths = ws.geometry.paths;
      prev_r = ws.moment_arm_generalized;
    }
  }
  EXPECT_GT(checked, 0);
  std::cout << GetParam().file << ": " << checked << " steps checked, " << explained
            << " jumps at reported model discontinuities\n";
}

// Analytic moment arms against central differences of length (h = 1e-6:
// truncation ~1e-12 m, rounding ~1e-10 m), at random poses, for every free
// coordinate; poses where a path switches (wrap on/off, conditional point)
// between q-h and q+h are excluded.
TEST_P(ReferenceModel, MomentArmsEqualLengthDerivative) {
  TRUNKFES_REQUIRE_REFERENCE(GetParam().file);
  const Model m = read_osim_file((test::reference_models_dir() / GetParam().file).string());
  PoseWorkspace ws = make_pose_workspace(m), wp = make_pose_workspace(m), wm = make_pose_workspace(m);
  std::mt19937_64 rng(7);
  double worst = 0.0, worst_ellipsoid = 0.0;
  int compared = 0;
  for (int pose = 0; pose < 6; ++pose) {
    std::vector<double> q = m.default_coordinates();
    for (int c : ws.free) {
      const Coordinate& co = m.coordinates[c];
      const double lo = std::max(co.range_min, -M_PI), hi = std::min(co.range_max, M_PI);
      q[c] = lo + (hi - lo) * std::uniform_real_distribution<double>(0.1, 0.9)(rng);
    }
    apply_couplers(m, q);
    ws.kin.q = q;
    evaluate_pose(m, ws);
    // Paths over an ellipsoid carry the geodesic's integration error (about
    // 1e-8 m, changing with the step count), too rough for h = 1e-6: they are
    // differenced with h = 1e-4 and held to the 1e-5 m of issue 10's section 5.
    auto over_ellipsoid = [&](std::size_t i) {
      for (std::size_t w = 0; w < ws.geometry.paths[i].wrap_active.size(); ++w)
        if (ws.geometry.paths[i].wrap_active[w] &&
            m.wrap_objects[m.muscles[i].wraps[w].wrap_object].shape == WrapShape::Ellipsoid)
          return true;
      return false;
    };
    for (const bool ellipsoid : {false, true}) {
      const double h = ellipsoid ? 1e-4 : 1e-6, tolerance = ellipsoid ? 1e-5 : 1e-6;
      for (std::size_t j = 0; j < ws.free.size(); ++j) {
        std::vector<double> qp = q, qm = q;
        qp[ws.free[j]] += h;
        qm[ws.free[j]] -= h;
        apply_couplers(m, qp);
        apply_couplers(m, qm);
        wp.kin.q = qp;
        wm.kin.q = qm;
        evaluate_pose(m, wp);
        evaluate_pose(m, wm);
        for (std::size_t i = 0; i < m.muscles.size(); ++i) {
          if (over_ellipsoid(i) != ellipsoid) continue;
          const auto &a = ws.geometry.paths[i], &b = wp.geometry.paths[i], &c = wm.geometry.paths[i];
          auto same = [](const MusclePath& x, const MusclePath& y) {
            if (x.wrap_active != y.wrap_active || x.nodes.size() != y.nodes.size()) return false;
            for (std::size_t k = 0; k < x.nodes.size(); ++k)
              if (x.nodes[k].point != y.nodes[k].point) return false;
            return true;
          };
          if (!same(a, b) || !same(a, c)) continue;
          const double fd = -(wp.geometry.length[i] - wm.geometry.length[i]) / (2 * h);
          const double an = ws.moment_arm_generalized(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
          worst = std::max(worst, std::abs(fd - an));
          if (ellipsoid) worst_ellipsoid = std::max(worst_ellipsoid, std::abs(fd - an));
          EXPECT_NEAR(an, fd, tolerance) << m.muscles[i].name << " about " << m.coordinates[ws.free[j]].name;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 100);
  RecordProperty("worst_abs_error_m", std::to_string(worst));
  std::cout << GetParam().file << ": " << compared << " moment arms compared, worst |analytic - FD| = " << worst
            << " m (over ellipsoids " << worst_ellipsoid << " m)\n";
}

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
