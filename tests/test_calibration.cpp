// Calibration of the unpublished seated posture (analysis/calibration.hpp): a known answer is found
// again, the scan is the study itself at each value, the choice and intervals follow their rule,
// sensitivities are central differences, and the result does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/analysis/calibration.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/verification/verification.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

// The reference study on a 5 deg grid (ranges then come in 5 deg steps; the load at nominal does
// not depend on the grid).
StudyDefinition coarse_reference() {
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"step = 1 }", "step = 5 }"}, {"step = 1 }", "step = 5 }"}}) {
    const auto pos = text.find(from);
    text.replace(pos, from.size(), to);
  }
  return read_study_string(text, std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference_coarse.toml");
}

const Model& model() {
  static const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  return m;
}

// The study's own summary at one setting, run independently of calibrate().
StudyResult study_at(StudyDefinition study, double tilt_deg, const std::vector<int>& cases) {
  set_subject_setting(study, "seated_pelvic_tilt_deg", tilt_deg);
  return run_study_streamed(model(), plan_study(model(), study, cases), 2,
                            [](long, std::vector<std::vector<PostureSolution>>&) {});
}

TEST(Calibration, FindsAKnownTiltAgain) {
  // The target is the model's own load at nominal at 7 deg: the scan must choose 7, meet it with no
  // residual, and no other scanned value may (the load changes by several N per degree).
  StudyDefinition study = coarse_reference();
  const double load7 = find_case_result(study_at(study, 7.0, {1, 8}), 8).load_at_nominal;
  study.calibration.targets = {{8, CalibrationQuantity::LoadAtNominal, load7, 1.0}};
  study.calibration.unknowns = {{"seated_pelvic_tilt_deg", 0.0, 12.0, 1.0, 2.0}};
  study.calibration.confirm.clear();
  const CalibrationResult r = calibrate(model(), study, 2);
  ASSERT_EQ(r.scan.size(), 13u);
  EXPECT_EQ(r.scan[r.chosen].unknowns[0], 7.0);
  EXPECT_EQ(r.scan[r.chosen].values[0], load7);
  EXPECT_EQ(r.scan[r.chosen].met, 1);
  EXPECT_EQ(r.all_admitted[0].admitted, 1);
  EXPECT_EQ(r.all_admitted[0].low, 7.0);
  EXPECT_EQ(r.all_admitted[0].high, 7.0);
  // The sensitivity is the central difference over +-2 deg, from two independent runs.
  const double lo = find_case_result(study_at(study, 5.0, {1, 8}), 8).load_at_nominal;
  const double hi = find_case_result(study_at(study, 9.0, {1, 8}), 8).load_at_nominal;
  ASSERT_EQ(r.sensitivity.size(), 1u);
  EXPECT_TRUE(r.sensitivity[0].fitted);
  EXPECT_DOUBLE_EQ(r.sensitivity[0].effect[0], (hi - lo) / 4.0);
  EXPECT_GT(r.sensitivity[0].effect[0], 1.0);  // N per deg: leaning back lets the hands hold more
}

TEST(Calibration, ScanIsTheStudyAtEachValueAndTheChoiceFollowsItsRule) {
  StudyDefinition study = coarse_reference();
  study.calibration.unknowns[0].from = 0;
  study.calibration.unknowns[0].to = 20;
  study.calibration.unknowns[0].step = 5;
  const CalibrationResult r = calibrate(model(), study, 2);
  ASSERT_EQ(r.scan.size(), 5u);
  EXPECT_EQ(r.cases, (std::vector<int>{1, 8}));
  const auto& targets = study.calibration.targets;
  for (std::size_t i : {std::size_t{0}, std::size_t{3}}) {  // two values, rerun as plain studies
    const StudyResult s = study_at(study, r.scan[i].unknowns[0], {1, 8});
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const double v = headline_value(find_case_result(s, targets[t].case_id), targets[t].quantity);
      EXPECT_EQ(r.scan[i].values[t], v) << i << " " << t;
    }
    EXPECT_EQ(r.scan[i].feasible_percent[1], find_case_result(s, 8).feasible_percent_of_case1);
  }
  // The chosen value meets the most targets, then has the least residual over those it meets.
  for (const CalibrationPoint& p : r.scan) {
    int met = 0;
    double score = 0;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const double z = (p.values[t] - targets[t].value) / targets[t].tolerance;
      if (std::abs(z) <= 1) {
        ++met;
        score += z * z;
      }
    }
    EXPECT_EQ(p.met, met);
    EXPECT_NEAR(p.score_met, score, 1e-12);
    EXPECT_TRUE(met < r.scan[r.chosen].met || (met == r.scan[r.chosen].met && score >= r.scan[r.chosen].score_met));
  }
  // Each target's interval is where it is met, read off the scan.
  for (std::size_t t = 0; t < targets.size(); ++t) {
    int n = 0;
    for (const CalibrationPoint& p : r.scan) n += std::abs(p.values[t] - targets[t].value) <= targets[t].tolerance;
    EXPECT_EQ(r.admitted[0][t].admitted, n) << t;
  }
  // The fixed settings are reported, not fitted.
  ASSERT_EQ(r.sensitivity.size(), 4u);
  EXPECT_TRUE(r.sensitivity[0].fitted);
  for (std::size_t k = 1; k < 4; ++k) EXPECT_FALSE(r.sensitivity[k].fitted) << r.sensitivity[k].setting;
  // Deterministic whatever the thread count.
  const CalibrationResult one = calibrate(model(), study, 1);
  for (std::size_t i = 0; i < r.scan.size(); ++i) EXPECT_EQ(one.scan[i].values, r.scan[i].values);
  EXPECT_EQ(one.chosen, r.chosen);
}

TEST(Calibration, ReferenceStudyTiltMeetsFlexionAndLoadButNotExtension) {
  // The reference study's recorded tilt, on its own grid: the finding the study file states.
  const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  const StudyResult r = study_at(study, subject_setting(study, "seated_pelvic_tilt_deg"), {1, 7, 8});
  const CaseResult& c8 = find_case_result(r, 8);
  EXPECT_NEAR(c8.max_flexion_deg, 49.0, 5.0);
  EXPECT_NEAR(c8.load_at_nominal, 144.0, 0.2 * 144.0);
  EXPECT_NEAR(c8.max_lateral_bend_deg, 16.0, 5.0);
  EXPECT_GT(c8.max_extension_deg, 9.0 + 5.0);  // the one target missed (see the study file)
  VerificationFindings checks;
  add_headline_checks(model(), study, checks, 2);
  ASSERT_EQ(checks.checks.size(), 8u);  // seven targets and the RA comparison
  int failing = 0;
  for (const auto& c : checks.checks) failing += c.fails();
  EXPECT_EQ(failing, 0);  // every miss is a stated finding
}

TEST(Calibration, LoadPointPlacementTurnsWithThePelvis) {
  // From the hip axis to L5-S1 is a vector of the pelvis: a posterior tilt t turns it back by t
  // in the seat's gravity frame. The hands are on the midline.
  StudyDefinition a = coarse_reference(), b = a;
  set_subject_setting(a, "seated_pelvic_tilt_deg", 0.0);
  set_subject_setting(b, "seated_pelvic_tilt_deg", 10.0);
  const LoadPointPlacement pa = nominal_load_point_placement(model(), make_study_setup(model(), a));
  const LoadPointPlacement pb = nominal_load_point_placement(model(), make_study_setup(model(), b));
  const Vec3 va = pa.from_hip_axis - pa.from_l5s1, vb = pb.from_hip_axis - pb.from_l5s1;
  const double t = 10.0 * kDeg;
  EXPECT_NEAR(vb.x(), std::cos(t) * va.x() - std::sin(t) * va.y(), 1e-12);
  EXPECT_NEAR(vb.y(), std::sin(t) * va.x() + std::cos(t) * va.y(), 1e-12);
  EXPECT_NEAR(pa.from_hip_axis.z(), 0.0, 1e-12);
  EXPECT_GT(pa.from_l5s1.x(), 0.2);  // forearms forward, ahead of the spine
}

}  // namespace
}  // namespace trunkfes
