// The seated model against SPEC section 3's published data: each check that
// the model meets is asserted here with its tolerance. (Checks the model still
// misses are reported by `trunkfes verify` and tracked in issue 3.)
#include <gtest/gtest.h>

#include <cmath>

#include "modelfile/osim_reader.hpp"
#include "study/study_file.hpp"
#include "verification/verification.hpp"

namespace trunkfes {
namespace {

const VerificationReport& report() {
  static const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  static const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  static const VerificationReport r = verify_seated_model(m, make_study_setup(m, study));
  return r;
}

TEST(Verification, HamstringMomentArms) {
  // Arnold et al. 2000: maximum moment arms SM 5.7 +- 0.6 cm, ST 7.1 +- 0.2 cm; within two SD.
  EXPECT_NEAR(report().sm_max_moment_arm, 0.057, 2 * 0.006);
  EXPECT_NEAR(report().st_max_moment_arm, 0.071, 2 * 0.002);
  // Nemeth & Ohlsen 1985: hamstring moment arms up to about 8 cm.
  EXPECT_GE(report().hamstring_max_moment_arm, 0.06);
  EXPECT_LE(report().hamstring_max_moment_arm, 0.09);
}

TEST(Verification, IliopsoasIsAHipFlexorOverTheRange) {
  // Arnold et al. 2000: iliopsoas flexes the hip from 0 to 90 deg; moment arms of a few cm.
  EXPECT_GT(report().iliopsoas_min_moment_arm, 0.0);
  EXPECT_LT(report().iliopsoas_max_moment_arm, 0.05);
}

TEST(Verification, ErectorSpinaeMomentArmConstantAboveL5S1) {
  // Reference study: ES moment arm about constant from neutral to 45 deg trunk flexion at every
  // lumbar level but L5-S1 (checked separately); "about constant" taken as within 5 %.
  ASSERT_EQ(report().es_change_at_45.size(), 6u);
  for (std::size_t l = 1; l < 6; ++l) EXPECT_LE(std::abs(report().es_change_at_45[l]), 0.05) << report().es_levels[l];
}

TEST(Verification, ErectorSpinaeMomentArmFallsAtL5S1) {
  // SPEC / reference study: at L5-S1 the ES moment arm falls about 10 % by 45 deg trunk flexion;
  // asserted as a fall of 5-15 %.
  ASSERT_EQ(report().es_levels.front(), "L5_S1");
  EXPECT_LE(report().es_change_at_45.front(), -0.05);
  EXPECT_GE(report().es_change_at_45.front(), -0.15);
}

TEST(Verification, PsoasMomentAboutL5S1) {
  // Bogduk et al. 1992: 13.6, 17.9 and 30.5 N m (extended, erect, flexed), one side; within 25 %.
  const double published[3] = {13.6, 17.9, 30.5};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(report().psoas_l5s1_moment[k], published[k], 0.25 * published[k]) << k;
  EXPECT_LT(report().psoas_l5s1_moment[0], report().psoas_l5s1_moment[1]);  // and it grows with flexion
  EXPECT_LT(report().psoas_l5s1_moment[1], report().psoas_l5s1_moment[2]);
}

TEST(Verification, HipExtensionStrengthPeak) {
  // Inman et al. 1981: highest extension moment near 70 deg hip flexion with the knee at 120 deg.
  EXPECT_GE(report().hip_extension_peak_deg_knee120, 55.0);
  EXPECT_LE(report().hip_extension_peak_deg_knee120, 85.0);
}

TEST(Verification, SpecificTensionsInRange) {
  EXPECT_GE(report().specific_tension_min, 22.0);
  EXPECT_LE(report().specific_tension_max, 100.0);
}

TEST(Verification, NonDisabledHoldsAmpleFlexedAndBentPostures) {
  // SPEC section 3: with non-disabled parameters the model can hold ample flexed and laterally bent
  // postures; criterion: the region connected to nominal reaches 45 deg flexion and 15 deg lateral bend.
  EXPECT_GE(report().nd_max_flexion_deg, 45.0);
  EXPECT_GE(report().nd_max_lateral_deg, 15.0);
  EXPECT_GT(report().nd_feasible_fraction, 0.5);
}

TEST(Verification, ReportHasEveryCheckAndFigure) {
  EXPECT_EQ(report().checks.size(), 17u);  // 15 criteria and 2 reported lines
  int reported = 0;
  for (const auto& c : report().checks) reported += c.reported;
  EXPECT_EQ(reported, 2);
  EXPECT_EQ(report().figures.size(), 9u);
  for (const auto& f : report().figures) EXPECT_FALSE(f.plot.series.empty()) << f.name;
}

}  // namespace
}  // namespace trunkfes
