// The seated user under the posture controller (issue 16, section 2): the exported table as
// feedforward with PD feedback on trunk pitch and roll holds the trunk against a small push and
// follows a reach, and falls against a push beyond the case's capacity; without feedback the
// upright trunk falls (the open-loop instability the linearisation finds).
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/dynamics/closed_loop.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/study/resolve.hpp>

namespace trunkfes {
namespace {

struct Case8 {
  StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  Model model = read_osim_file(study.model_path);
  SeatedSetup setup = make_study_setup(model, study);
  ControllerExport x = export_controller(model, study, 8, 2);
};
const Case8& case8() {
  static const Case8 c;
  return c;
}

Scenario hold_with_push(double force_n, double start_s = 0.5, double duration_s = 0.2) {
  Scenario s;
  s.name = "push";
  s.duration = 3.0;
  s.desired = {{0.0, 0.0, 0.0}};
  s.shoulder_push = {{start_s, duration_s, Vec3(force_n, 0.0, 0.0)}};
  return s;
}

SimulationResult run(const Scenario& s, bool feedback = true) {
  const Case8& c = case8();
  ClosedLoopSettings settings;
  settings.feedback = feedback;
  return simulate_closed_loop(c.model, c.setup, c.x.table, s, settings, {});
}

double largest_excitation(const SimulationResult& r) {
  double most = 0;
  for (const SimulationFrame& f : r.frames) most = std::max(most, f.excitation.maxCoeff());
  return most;
}

// Held upright with nothing pushing, the table's excitations are the equilibrium and the
// feedback has nothing to correct: the trunk stays where it is.
TEST(ClosedLoop, HoldsStillWithNoDisturbance) {
  const SimulationResult r = run(hold_with_push(0.0));
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.frames.size(), 151u);  // 3 s at 50 Hz, and the end
  EXPECT_LT(r.max_pitch_error, 1e-9);
  EXPECT_LT(r.max_roll_error, 1e-9);
}

// 20 N forward at the shoulders for 0.2 s: the feedback brings the trunk back (within a degree
// 2.3 s later) without saturating a channel; the table alone (open loop, the unstable upright
// equilibrium) lets it fall.
TEST(ClosedLoop, RecoversFromASmallPush) {
  const SimulationResult r = run(hold_with_push(20.0));
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.max_pitch_error, 0.5 * kDeg);  // the push moved it
  EXPECT_LT(r.max_pitch_error, 5.0 * kDeg);
  const SimulationFrame& last = r.frames.back();
  EXPECT_LT(std::abs(last.pitch - last.desired_pitch), 1.0 * kDeg);
  EXPECT_LT(largest_excitation(r), 1.0);
  EXPECT_GT(r.frames[30].shoulder_push.x(), 0.0);  // the push is recorded while it acts (0.5 to 0.7 s)
  const SimulationResult open = run(hold_with_push(20.0), false);
  EXPECT_TRUE(open.fell);
  EXPECT_GT(open.fell_at, 0.5);
}

// 400 N for 0.2 s is beyond what the case's channels can resist: they saturate and the trunk
// passes the fall limit (30 degrees from the desired posture), where the simulation stops.
TEST(ClosedLoop, FallsAgainstAPushBeyondTheCasesCapacity) {
  const SimulationResult r = run(hold_with_push(400.0));
  EXPECT_TRUE(r.fell);
  EXPECT_EQ(largest_excitation(r), 1.0);
  const SimulationFrame& last = r.frames.back();
  EXPECT_NEAR(last.time, r.fell_at, 1e-12);
  EXPECT_GT(std::abs(last.pitch - last.desired_pitch), 30.0 * kDeg);
  EXPECT_LT(r.frames.size(), 151u);
}

// Between waypoints the desired posture is a half-cosine: the mean at mid-time with rate
// pi/2 x change / span, the waypoints' values with zero rate at them, held outside.
TEST(ClosedLoop, DesiredPostureMovesByAHalfCosine) {
  Scenario s;
  s.desired = {{1.0, 0.0, 0.1}, {3.0, 0.4, -0.1}};
  double pitch, roll, pitch_rate, roll_rate;
  s.desired_at(2.0, pitch, roll, pitch_rate, roll_rate);
  EXPECT_NEAR(pitch, 0.2, 1e-15);
  EXPECT_NEAR(roll, 0.0, 1e-15);
  EXPECT_NEAR(pitch_rate, M_PI / 2 * 0.4 / 2.0, 1e-15);
  EXPECT_NEAR(roll_rate, -M_PI / 2 * 0.2 / 2.0, 1e-15);
  s.desired_at(1.5, pitch, roll, pitch_rate, roll_rate);
  EXPECT_NEAR(pitch, 0.4 * (1 - std::cos(M_PI / 4)) / 2, 1e-15);
  for (const double t : {0.0, 1.0, 3.0, 9.0}) {
    s.desired_at(t, pitch, roll, pitch_rate, roll_rate);
    EXPECT_EQ(pitch, t < 2 ? 0.0 : 0.4) << t;
    EXPECT_EQ(pitch_rate, 0.0) << t;
  }
  s.seat_acceleration = {{1.0, 0.5, Vec3(-2, 0, 0)}, {1.2, 0.1, Vec3(-1, 0, 0)}};
  EXPECT_EQ(s.seat_acceleration_at(0.99).x(), 0.0);
  EXPECT_EQ(s.seat_acceleration_at(1.25).x(), -3.0);
  EXPECT_EQ(s.seat_acceleration_at(1.5).x(), 0.0);  // the end is not in the pulse
}

TEST(ClosedLoop, RefusesAScenarioWithoutWaypointsOrTime) {
  const Case8& c = case8();
  Scenario s;
  s.name = "empty";
  const auto message = [&](const Scenario& bad) {
    try {
      simulate_closed_loop(c.model, c.setup, c.x.table, bad, {}, {});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(s), "scenario 'empty': no desired posture (at least one waypoint)");
  s.desired = {{0.0, 0.0, 0.0}};
  s.duration = std::nan("");
  EXPECT_EQ(message(s), "scenario 'empty': the duration must be positive and finite");
  s.duration = 1.0;
  s.desired.push_back({0.0, 0.1, 0.0});
  EXPECT_EQ(message(s), "scenario 'empty': the desired postures' times must increase");
}

}  // namespace
}  // namespace trunkfes
