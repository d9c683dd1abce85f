// Muscle geometry on every model at hand: lengths continuous along sweeps of each free coordinate
// (a jump only where the path reports a switch) and analytic moment arms equal to the central
// difference of length. The committed models (tests/data/toy_leg.osim, the built-in seated model)
// always run; the three reference models skip when ../shared is absent. Then the muscle-analysis
// sweep of the library (statics/muscle_analysis.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <trunkfes/model/error.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/statics/muscle_analysis.hpp>
#include <trunkfes/statics/statics.hpp>
#include "test_support.hpp"

namespace trunkfes {
namespace {

struct ModelFile {
  const char* name;
  enum Where { TestData, BuiltIn, Reference } where;
};
void PrintTo(const ModelFile& f, std::ostream* os) { *os << f.name; }

const ModelFile kModels[] = {{"toy_leg.osim", ModelFile::TestData},
                             {"seated_trunk_hip.osim", ModelFile::BuiltIn},
                             {"gait2392_thelen2003muscle.osim", ModelFile::Reference},
                             {"Rajagopal2016.osim", ModelFile::Reference},
                             {"Model_Pose2Sim_muscles_flex.osim", ModelFile::Reference}};

class GeometryOf : public ::testing::TestWithParam<ModelFile> {};

Model load(const ModelFile& f) {
  switch (f.where) {
    case ModelFile::TestData:
      return read_osim_file(test::test_data(f.name).string());
    case ModelFile::BuiltIn:
      return read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
    case ModelFile::Reference:
      break;
  }
  return read_osim_file((test::reference_models_dir() / f.name).string());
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

TEST_P(GeometryOf, LengthsContinuousAlongSweeps) {
  if (GetParam().where == ModelFile::Reference) TRUNKFES_REQUIRE_REFERENCE(GetParam().name);
  const Model m = load(GetParam());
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
          EXPECT_TRUE(ok) << GetParam().name << ": " << m.muscles[i].name << " jumps " << jump << " m at " << co.name << " = "
                          << (lo + h * s) << " with no reported switch";
        }
      prev = ws.geometry.length;
      prev_paths = ws.geometry.paths;
      prev_r = ws.moment_arm_generalized;
    }
  }
  EXPECT_GT(checked, 0);
  std::cout << GetParam().name << ": " << checked << " steps checked, " << explained
            << " jumps at reported model discontinuities\n";
}

// Analytic moment arms against central differences of length (h = 1e-6:
// truncation ~1e-12 m, rounding ~1e-10 m), at random poses, for every free
// coordinate; poses where a path switches (wrap on/off, conditional point)
// between q-h and q+h are excluded.
TEST_P(GeometryOf, MomentArmsEqualLengthDerivative) {
  if (GetParam().where == ModelFile::Reference) TRUNKFES_REQUIRE_REFERENCE(GetParam().name);
  const Model m = load(GetParam());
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
    // differenced with h = 1e-4 and held to the 1e-5 m.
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
  std::cout << GetParam().name << ": " << compared << " moment arms compared, worst |analytic - FD| = " << worst
            << " m (over ellipsoids " << worst_ellipsoid << " m)\n";
}

INSTANTIATE_TEST_SUITE_P(Models, GeometryOf, ::testing::ValuesIn(kModels), [](const auto& info) {
  std::string n = info.param.name;
  return n.substr(0, n.find_first_of(".0123456789"));
});

// ------------------------------------------------------------------ the muscle-analysis sweep

TEST(MuscleAnalysis, SweepValuesAndUnits) {
  EXPECT_EQ(sweep_values(-10, 10, 5), (std::vector<double>{-10, -5, 0, 5, 10}));
  EXPECT_EQ(sweep_values(0, 1, 0.3).size(), 4u);    // 0, 0.3, 0.6, 0.9
  EXPECT_EQ(sweep_values(0, 0.9, 0.3).size(), 4u);  // the end reached within rounding
  EXPECT_EQ(sweep_values(2, 2, 1), (std::vector<double>{2}));
  EXPECT_THROW(sweep_values(0, 1, 0), InputError);
  EXPECT_THROW(sweep_values(0, 1, -1), InputError);
  EXPECT_THROW(sweep_values(1, 0, 1), InputError);
  EXPECT_THROW(sweep_values(0, 1e300, 1e-300), InputError);  // counted before it overflows
  EXPECT_THROW(sweep_values(0, 1e6, 1), InputError);         // 10^6 + 1 values
  EXPECT_EQ(sweep_values(0, 1e6 - 1, 1).size(), 1000000u);
  const Model m = read_osim_file(test::test_data("toy_leg.osim").string());
  const Coordinate& knee = m.coordinates[m.find_coordinate("knee_angle")];
  EXPECT_DOUBLE_EQ(coordinate_value(knee, 90.0, AngleUnit::Degrees), std::numbers::pi / 2);
  EXPECT_EQ(coordinate_value(knee, 0.5, AngleUnit::Radians), 0.5);
  EXPECT_THROW(settable_coordinate(m, "no_such"), InputError);
  try {
    settable_coordinate(m, "thoracic_flexion");
    ADD_FAILURE() << "a coupled coordinate was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("driven by a coupler"), std::string::npos) << e.what();
  }
}

// Each pose is the held values plus the swept one, evaluated as evaluate_pose does on its own,
// and the wrap events are exactly the changes of each muscle's active wraps between poses.
TEST(MuscleAnalysis, PosesAndWrapEventsFollowTheSweep) {
  const Model m = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
  const int hip = settable_coordinate(m, "femur_angle_r"), knee = settable_coordinate(m, "knee_flexion_r");
  std::vector<double> angles;
  for (double deg : sweep_values(-10, 120, 2)) angles.push_back(coordinate_value(m.coordinates[hip], deg, AngleUnit::Degrees));
  const std::vector<std::pair<int, double>> held = {{knee, 64 * kDeg}};
  PoseWorkspace ws = make_pose_workspace(m), direct = make_pose_workspace(m);
  std::vector<std::vector<std::vector<unsigned char>>> wraps;  // per pose, per muscle
  std::size_t visited = 0;
  const std::vector<WrapEvent> events = run_muscle_analysis(m, held, hip, angles, ws, [&](std::size_t p, const PoseWorkspace& w) {
    EXPECT_EQ(p, visited++);
    set_coordinates(m, direct.kin, {{knee, 64 * kDeg}, {hip, angles[p]}});
    evaluate_pose(m, direct);
    EXPECT_EQ(w.geometry.length, direct.geometry.length) << "pose " << p;
    wraps.emplace_back();
    for (const MusclePath& path : w.geometry.paths) wraps.back().push_back(path.wrap_active);
  });
  ASSERT_EQ(visited, angles.size());
  std::vector<WrapEvent> expected;
  for (std::size_t p = 1; p < wraps.size(); ++p)
    for (std::size_t i = 0; i < m.muscles.size(); ++i)
      for (std::size_t w = 0; w < wraps[p][i].size(); ++w)
        if (wraps[p][i][w] != wraps[p - 1][i][w])
          expected.push_back({static_cast<int>(i), static_cast<int>(w), wraps[p][i][w] != 0, p - 1, p});
  ASSERT_EQ(events.size(), expected.size());
  for (std::size_t k = 0; k < events.size(); ++k) {
    EXPECT_EQ(events[k].muscle, expected[k].muscle);
    EXPECT_EQ(events[k].wrap, expected[k].wrap);
    EXPECT_EQ(events[k].on, expected[k].on);
    EXPECT_EQ(events[k].before_pose, expected[k].before_pose);
    EXPECT_EQ(events[k].after_pose, expected[k].after_pose);
  }
  // Over -10..120 deg of hip flexion some wrap of the gluteus maximus or iliopsoas switches.
  EXPECT_FALSE(events.empty());
  // No sweep: one pose.
  std::size_t single = 0;
  EXPECT_TRUE(run_muscle_analysis(m, held, -1, {}, ws, [&](std::size_t, const PoseWorkspace&) { ++single; }).empty());
  EXPECT_EQ(single, 1u);
}

// The moment arm OpenSim reports about a coupled coordinate, the free coordinate's
// divided by the coupler's slope; the slope checked against a central difference of the couplers.
TEST(MuscleAnalysis, OpenSimMomentArmAboutACoupledCoordinate) {
  const Model model = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
  PoseWorkspace ws = make_pose_workspace(model);
  ws.kin.q = model.default_coordinates();
  const int l5 = model.find_coordinate("L5_S1_flexion"), l4 = model.find_coordinate("L4_L5_flexion");
  ASSERT_GE(l5, 0);
  ASSERT_GE(l4, 0);
  ws.kin.q[static_cast<std::size_t>(l5)] = 0.3;
  evaluate_pose(model, ws);
  const std::vector<int> coupled = coupled_coordinates(model);
  EXPECT_EQ(coupled.size(), 15u);  // three rotations at each of the five lumbar levels above L5-S1
  ASSERT_NE(std::find(coupled.begin(), coupled.end(), l4), coupled.end());
  auto dependent_at = [&](double q5) {
    std::vector<double> q = ws.kin.q;
    q[static_cast<std::size_t>(l5)] = q5;
    apply_couplers(model, q);
    return q[static_cast<std::size_t>(l4)];
  };
  const double h = 1e-6, slope = (dependent_at(0.3 + h) - dependent_at(0.3 - h)) / (2 * h);
  ASSERT_GT(std::abs(slope), 0.05);
  const auto free_l5 = static_cast<Eigen::Index>(std::find(ws.free.begin(), ws.free.end(), l5) - ws.free.begin());
  const int es = model.find_muscle("ES_r");
  EXPECT_NEAR(opensim_coupled_moment_arm(model, ws, es, l4), ws.moment_arm_generalized(es, free_l5) / slope, 1e-8);
  EXPECT_TRUE(std::isnan(opensim_coupled_moment_arm(model, ws, es, l5)));  // a free coordinate: not coupled
}

}  // namespace
}  // namespace trunkfes
