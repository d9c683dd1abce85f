// The seated user under the posture controller: the exported table as
// feedforward with PD feedback on trunk pitch and roll holds the trunk against a small push and
// follows a reach, and falls against a push beyond the case's capacity; without feedback the
// upright trunk falls (the open-loop instability the linearisation finds).
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/dynamics/closed_loop.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/setup/scenario_file.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "study_file_runs.hpp"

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

// 20 N forward at the shoulders for 0.2 s: the feedback brings the trunk back (within a tenth of
// a degree 2.3 s later) without saturating a channel; the table alone (open loop, the unstable
// upright equilibrium) lets it fall.
TEST(ClosedLoop, RecoversFromASmallPush) {
  const SimulationResult r = run(hold_with_push(20.0));
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.max_pitch_error, 0.2 * kDeg);  // the push moved it
  EXPECT_LT(r.max_pitch_error, 2.0 * kDeg);
  const SimulationFrame& last = r.frames.back();
  EXPECT_LT(std::abs(last.pitch - last.desired_pitch), 0.1 * kDeg);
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

// A forward reach to 20 degrees and back (2 s each way): the trunk follows within a degree,
// arrives, and comes back upright; and a braking wheelchair (2 m/s^2 for 0.5 s) is held.
TEST(ClosedLoop, FollowsAReachAndHoldsThroughBraking) {
  const std::string dir = std::string(TRUNKFES_SOURCE_DIR) + "/studies/scenarios/";
  const SimulationResult r = run(read_scenario_file(dir + "reach.toml"));
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.max_pitch_error, 1.0 * kDeg);
  EXPECT_NEAR(r.frames[175].time, 3.5, 1e-12);
  EXPECT_NEAR(r.frames[175].pitch, 20 * kDeg, 1.0 * kDeg);
  EXPECT_LT(std::abs(r.frames.back().pitch), 0.5 * kDeg);
  const SimulationResult braking = run(read_scenario_file(dir + "braking.toml"));
  EXPECT_FALSE(braking.fell);
  EXPECT_GT(braking.max_pitch_error, 0.5 * kDeg);  // the deceleration moves the trunk
  EXPECT_LT(braking.max_pitch_error, 5.0 * kDeg);
  EXPECT_LT(std::abs(braking.frames.back().pitch), 0.5 * kDeg);
}

// With rigid couplers the forward push pitches the trunk forward first (with tissue-carried
// levels the pelvis tilts forward and the lumbar spine extends: docs/simulation.md), and the
// loop holds it; the table's postures are not that system's equilibria, so the trunk settles a
// little off the desired posture.
TEST(ClosedLoop, RigidLevelsHoldAPushToo) {
  const Case8& c = case8();
  DynamicsSettings rigid;
  rigid.coupled_levels = CoupledLevels::Rigid;
  const SimulationResult r = simulate_closed_loop(c.model, c.setup, c.x.table, hold_with_push(50.0), {}, rigid);
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.frames.back().time, 2.99);
  double before = 0, during = -1;
  for (const SimulationFrame& f : r.frames) {
    if (f.time < 0.5) before = f.pitch;
    if (f.time > 0.5 && f.time < 0.8) during = std::max(during, f.pitch - before);
  }
  EXPECT_GT(during, 0.1 * kDeg);  // forward
  EXPECT_LT(r.max_pitch_error, 3.0 * kDeg);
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

// The scenarios shipped in studies/scenarios read as written.
TEST(ScenarioFile, ReadsTheShippedScenarios) {
  const std::string dir = std::string(TRUNKFES_SOURCE_DIR) + "/studies/scenarios/";
  const Scenario push = read_scenario_file(dir + "push.toml");
  EXPECT_EQ(push.name, "push");
  EXPECT_EQ(push.duration, 3.0);
  ASSERT_EQ(push.desired.size(), 1u);
  ASSERT_EQ(push.shoulder_push.size(), 1u);
  EXPECT_EQ(push.shoulder_push[0].value, Vec3(20, 0, 0));
  EXPECT_EQ(push.shoulder_push[0].start, 0.5);
  EXPECT_EQ(push.shoulder_push[0].duration, 0.2);
  const Scenario braking = read_scenario_file(dir + "braking.toml");
  ASSERT_EQ(braking.seat_acceleration.size(), 1u);
  EXPECT_EQ(braking.seat_acceleration[0].value, Vec3(-2, 0, 0));
  const Scenario reach = read_scenario_file(dir + "reach.toml");
  ASSERT_EQ(reach.desired.size(), 4u);
  EXPECT_EQ(reach.desired[2].time, 4.0);
  EXPECT_NEAR(reach.desired[2].pitch, 20 * kDeg, 1e-15);
  EXPECT_EQ(reach.desired[2].roll, 0.0);
}

struct BadScenario {
  std::string text, message;
};
class ScenarioFileErrors : public ::testing::TestWithParam<BadScenario> {};

// Each error names the file, the line and the key, and what was expected.
TEST_P(ScenarioFileErrors, NameTheLineAndTheKey) {
  try {
    read_scenario_string(GetParam().text, "s.toml");
    FAIL() << "expected an error";
  } catch (const StudyFileError& e) {
    EXPECT_EQ(std::string(e.what()), GetParam().message);
  }
}

const char* const kWaypoint = "[[desired]]\ntime_s = 0\n";
INSTANTIATE_TEST_SUITE_P(
    Cases, ScenarioFileErrors,
    ::testing::Values(
        BadScenario{std::string("duration_s = 1\nspeed = 2\n") + kWaypoint, "s.toml:2: speed: unknown key"},
        BadScenario{kWaypoint, "s.toml:1: duration_s: missing"},
        BadScenario{"duration_s = 0\n" + std::string(kWaypoint), "s.toml:1: duration_s: expected 0 < seconds <= 3600"},
        BadScenario{"duration_s = 1\n", "s.toml:1: desired: missing: give at least one [[desired]] waypoint"},
        BadScenario{"duration_s = 1\n" + std::string(kWaypoint) + kWaypoint,
                    "s.toml:5: desired 2.time_s: the waypoints' times must increase"},
        BadScenario{"duration_s = 1\n[[desired]]\ntime_s = 0\npitch_deg = 100\n",
                    "s.toml:2: desired 1: pitch_deg and roll_deg must lie within +-90"},
        BadScenario{"duration_s = 1\n[[desired]]\ntime_s = nan\n", "s.toml:3: desired 1.time_s: must be a finite number"},
        BadScenario{"duration_s = 1\n" + std::string(kWaypoint) + "[[shoulder_push]]\nstart_s = -1\nduration_s = 1\n",
                    "s.toml:4: shoulder_push 1: start_s and duration_s must be >= 0"},
        BadScenario{
            "duration_s = 1\n" + std::string(kWaypoint) + "[[shoulder_push]]\nstart_s = 0\nduration_s = 1\nforward_m_s2 = 1\n",
            "s.toml:7: shoulder_push 1.forward_m_s2: unknown key"},
        BadScenario{"duration_s = 1\ndesired = 3\n", "s.toml:2: desired: expected [[desired]] tables"},
        BadScenario{"duration_s = 1\n" + std::string(kWaypoint) + "[[desired]]\ntime_s = 1.5\n",
                    "s.toml:5: desired 2.time_s: after duration_s: the simulation never reaches it"},
        BadScenario{"duration_s = 1\n" + std::string(kWaypoint) + "[[seat_acceleration]]\nstart_s = 1\nduration_s = 0.1\n",
                    "s.toml:5: seat_acceleration 1.start_s: at or after duration_s: it would never act"},
        BadScenario{"name = \"two\\nlines\"\nduration_s = 1\n" + std::string(kWaypoint),
                    "s.toml:1: name: must not contain control characters (a newline or tab would break file headers)"},
        BadScenario{"duration_s = [1\n", "s.toml:1: not valid TOML: Error while parsing array: encountered end-of-file"}));

TEST(ScenarioFile, AMissingFileIsNamed) {
  try {
    read_scenario_file("/nonexistent/scenario.toml");
    FAIL();
  } catch (const StudyFileError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scenario.toml: cannot open the scenario file");
  }
}

}  // namespace
}  // namespace trunkfes
