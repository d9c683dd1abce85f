// The seated model against published data: each check that
// the model meets is asserted here with its tolerance. (Checks the model still
// misses are reported by `trunkfes verify`.)
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/study_settings.hpp>
#include <trunkfes/verification/verification.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

const VerificationReport& report() {
  static const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  static const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  static const VerificationReport r = verify_seated_model(m, make_study_setup(m, study));
  return r;
}

// The same with the literature strength profile and its seated posture
// (studies/literature_strength.toml): the strengths fitted to young adults' published moments.
const VerificationReport& literature_report() {
  static const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/literature_strength.toml");
  static const Model m = [] {
    Model x = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
    apply_strength_profile(x, study);
    return x;
  }();
  static const VerificationReport r = verify_seated_model(m, make_study_setup(m, study));
  return r;
}

TEST(Verification, HamstringMomentArms) {
  // Arnold et al. 2000: maximum moment arms SM 5.7 +- 0.6 cm, ST 7.1 +- 0.2 cm; within two SD.
  EXPECT_NEAR(report().hip_moment_arms.semimembranosus_max, 0.057, 2 * 0.006);
  EXPECT_NEAR(report().hip_moment_arms.semitendinosus_max, 0.071, 2 * 0.002);
  // Nemeth & Ohlsen 1985: hamstring moment arms up to about 8 cm.
  EXPECT_GE(report().hip_moment_arms.hamstring_max, 0.06);
  EXPECT_LE(report().hip_moment_arms.hamstring_max, 0.09);
}

TEST(Verification, IliopsoasIsAHipFlexorOverTheRange) {
  // Arnold et al. 2000: iliopsoas flexes the hip from 0 to 90 deg; moment arms of a few cm.
  EXPECT_GT(report().hip_moment_arms.iliopsoas_min, 0.0);
  EXPECT_LT(report().hip_moment_arms.iliopsoas_max, 0.05);
}

TEST(Verification, ErectorSpinaeMomentArmConstantAboveL5S1) {
  // Reference study: ES moment arm about constant from neutral to 45 deg trunk flexion at every
  // lumbar level but L5-S1 (checked separately); "about constant" taken as within 5 %.
  ASSERT_EQ(report().es_moment_arms.change_at_45.size(), 6u);
  for (std::size_t l = 1; l < 6; ++l)
    EXPECT_LE(std::abs(report().es_moment_arms.change_at_45[l]), 0.05) << report().es_moment_arms.levels[l];
}

TEST(Verification, ErectorSpinaeMomentArmFallsAtL5S1) {
  // The reference study: at L5-S1 the ES moment arm falls about 10 % by 45 deg trunk flexion;
  // asserted as a fall of 5-15 %.
  ASSERT_EQ(report().es_moment_arms.levels.front(), "L5_S1");
  EXPECT_LE(report().es_moment_arms.change_at_45.front(), -0.05);
  EXPECT_GE(report().es_moment_arms.change_at_45.front(), -0.15);
}

TEST(Verification, PsoasMomentAboutL5S1) {
  // Bogduk et al. 1992: 13.6, 17.9 and 30.5 N m (extended, erect, flexed), one side; within 25 %.
  const double published[3] = {13.6, 17.9, 30.5};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(report().psoas_l5s1_moment[k], published[k], 0.25 * published[k]) << k;
  EXPECT_LT(report().psoas_l5s1_moment[0], report().psoas_l5s1_moment[1]);  // and it grows with flexion
  EXPECT_LT(report().psoas_l5s1_moment[1], report().psoas_l5s1_moment[2]);
}

TEST(Verification, LumbarExtensionStrengthPeaksInFlexion) {
  // Keller & Roy 2002: the maximum lumbar extension moment peaks near 50 deg of trunk flexion;
  // asserted as a peak at 40-50 deg (the curves run from -20 to 50 deg), about L5-S1, seated,
  // non-disabled strength.
  EXPECT_GE(report().lumbar_strength_shape.extension_peak_deg, 40.0);
  EXPECT_LE(report().lumbar_strength_shape.extension_peak_deg, 50.0);
}

TEST(Verification, LumbarExtensionFlexionRatioMoreThanDoubles) {
  // Keller & Roy 2002: the extension/flexion strength ratio rises about linearly from -20 to 50 deg,
  // more than doubling; asserted as ratio(50)/ratio(-20) > 2 with a linear fit R^2 >= 0.9.
  EXPECT_GT(report().lumbar_strength_shape.ratio_gain, 2.0);
  EXPECT_GE(report().lumbar_strength_shape.ratio_r2, 0.9);
}

TEST(Verification, HipExtensionStrengthPeak) {
  // Inman et al. 1981: highest extension moment near 70 deg hip flexion with the knee at 120 deg.
  EXPECT_GE(report().hip_strength_peaks.extension_peak_deg_knee120, 55.0);
  EXPECT_LE(report().hip_strength_peaks.extension_peak_deg_knee120, 85.0);
}

TEST(Verification, SpecificTensionsInRange) {
  EXPECT_GE(report().specific_tension_min, 22.0);
  EXPECT_LE(report().specific_tension_max, 100.0);
}

TEST(Verification, NonDisabledHoldsAmpleFlexedAndBentPostures) {
  // With non-disabled parameters the model can hold ample flexed and laterally bent
  // postures; criterion: the region connected to nominal reaches 45 deg flexion and 15 deg lateral bend.
  EXPECT_GE(report().non_disabled.max_flexion_deg, 45.0);
  EXPECT_GE(report().non_disabled.max_lateral_deg, 15.0);
  EXPECT_GT(report().non_disabled.feasible_fraction, 0.5);
}

TEST(Verification, KellerRoySensitivityStartsFromTheModel) {
  // With no tendon change the sensitivity curves give the lumbar strength criteria of the model itself.
  for (const StrengthSensitivity* s : {&report().keller_roy_sensitivity.es, &report().keller_roy_sensitivity.psoas}) {
    ASSERT_EQ(s->ratio_gain.size(), 33u);  // -4 to 4 cm in 0.25 cm steps
    EXPECT_EQ(s->tendon_change_m[16], 0.0);
    EXPECT_EQ(s->flexion_peak_deg[16], report().lumbar_strength_shape.flexion_peak_deg);
    EXPECT_EQ(s->extension_peak_deg[16], report().lumbar_strength_shape.extension_peak_deg);
    EXPECT_EQ(s->ratio_gain[16], report().lumbar_strength_shape.ratio_gain);
    EXPECT_EQ(s->ratio_r2[16], report().lumbar_strength_shape.ratio_r2);
  }
}

TEST(Verification, KellerRoySensitivityFollowsTheFibreLength) {
  // A longer tendon shortens the fibre along the tendon by exactly that length at every posture:
  // with constant-thickness pennation, l = sqrt((x - d)^2 + h^2), h = l0 sin(alpha0) (Lambrecht et al. 2009's Table 1).
  auto expect_fibre = [](const StrengthSensitivity& s, double l0, double alpha_deg) {
    const double h = l0 * std::sin(alpha_deg * M_PI / 180.0);
    const double x0 = std::sqrt(std::pow(s.upright_fiber_length[16] * l0, 2) - h * h);
    for (std::size_t i = 0; i < s.tendon_change_m.size(); ++i)
      EXPECT_NEAR(s.upright_fiber_length[i], std::hypot(x0 - s.tendon_change_m[i], h) / l0, 1e-12) << i;
  };
  expect_fibre(literature_report().keller_roy_sensitivity.es, 0.127, 13.0);
  expect_fibre(literature_report().keller_roy_sensitivity.psoas, 0.137, 8.0);
  const StrengthSensitivity& es = literature_report().keller_roy_sensitivity.es;
  const StrengthSensitivity& pm = literature_report().keller_roy_sensitivity.psoas;
  for (std::size_t i = 1; i < es.ratio_gain.size(); ++i) {
    // ES on the ascending limb: shorter fibres lose more force at -20 deg than at 50 deg, so the
    // extension/flexion ratio gains more -- up to +2 cm, where ES at -20 deg reaches the lower end
    // of the force-length curve (0.4 of optimal) and further shortening only costs force at 50 deg.
    if (es.tendon_change_m[i] <= 0.02 + 1e-12) {
      EXPECT_GT(es.ratio_gain[i], es.ratio_gain[i - 1]) << i;
    }
    EXPECT_EQ(es.flexion_peak_deg[i], es.flexion_peak_deg[16]) << i;  // the flexors are untouched
  }
  // A longer psoas (tendon change < 0) keeps its force as trunk flexion shortens it while its L5-S1
  // moment arm grows (Bogduk): from the model's length on, the flexion peak moves into flexion (up
  // to 1.5 cm longer; beyond, it stays past 20 deg within a degree) and the ratio gain falls.
  for (std::size_t i = 16; i > 0; --i) {
    if (pm.tendon_change_m[i - 1] >= -0.015 - 1e-12) {
      EXPECT_GE(pm.flexion_peak_deg[i - 1], pm.flexion_peak_deg[i]) << i;
    } else {
      EXPECT_GE(pm.flexion_peak_deg[i - 1], 20.0) << i;
    }
    EXPECT_LT(pm.ratio_gain[i - 1], pm.ratio_gain[i]) << i;
  }
  // The finding reported: the model misses the flexion peak
  // (accepted), and a slightly longer psoas would meet all three criteria with ES nearly unchanged.
  EXPECT_FALSE(literature_report().lumbar_strength_shape.flexion_peak_deg >= 20 &&
               literature_report().lumbar_strength_shape.flexion_peak_deg <= 30);
  ASSERT_FALSE(std::isnan(literature_report().keller_roy_sensitivity.psoas_tendon_change_m));
  EXPECT_LT(literature_report().keller_roy_sensitivity.psoas_tendon_change_m, 0.0);
  EXPECT_GE(literature_report().keller_roy_sensitivity.psoas_tendon_change_m, -0.01);
  EXPECT_LE(std::abs(literature_report().keller_roy_sensitivity.es_tendon_change_m), 0.005);
}

TEST(Verification, KellerRoyCriteriaOverTheSpecificTensionGrid) {
  // Specific tension of ES, RA, EO, IO and PM on 11 levels each over 22-100 N/cm^2 (the published range):
  // every combination counted; meeting all three criteria implies meeting both peak criteria; the
  // grid moves the ratio gain beyond the model's own.
  EXPECT_EQ(literature_report().keller_roy_sensitivity.specific_tension_combinations, 161051);
  EXPECT_LE(literature_report().keller_roy_sensitivity.specific_tension_all_three,
            literature_report().keller_roy_sensitivity.specific_tension_both_peaks);
  EXPECT_GT(literature_report().keller_roy_sensitivity.specific_tension_both_peaks,
            0);  // after the strength tuning some do
  EXPECT_GT(literature_report().keller_roy_sensitivity.specific_tension_best_gain,
            literature_report().lumbar_strength_shape.ratio_gain);
}

TEST(Verification, GluteusMaximusOverItsWrapsFollowsRajagopal) {
  // G1-G3 over the femoral neck, ilium and ischium wraps. Against
  // Rajagopal et al. 2016's wrapped gluteus maximus (the in vivo data of Nemeth & Ohlsen 1985 are
  // not reachable here): each part within 1 cm at every 5 deg of hip flexion 55-85 deg.
  const GluteusMaximusPaths& g = report().gluteus_maximus;
  ASSERT_EQ(g.hip_deg.size(), static_cast<std::size_t>(kRajagopalGluteusSteps));
  for (int i = 0; i < 3; ++i) EXPECT_LE(g.worst_difference[i], 0.01) << "G" << i + 1;
  // Usable seated paths: no wrap switching at 56-85 deg, no length jump over 0-100 deg (the length
  // change per degree equals the moment arm's integral within 0.1 mm), no part turning flexor.
  EXPECT_TRUE(g.wraps_constant_in_seated_range);
  EXPECT_LT(g.worst_length_mismatch, 1e-4);
  EXPECT_GT(g.min_moment_arm_to_100, 0.02);
  // Stronger than Delp's via-point paths in sitting, as the reference study's wraps made them:
  // the Fmax-weighted moment arm at 65 deg above the 3.35 cm the via-point paths gave at 64 deg.
  const double fmax[3] = {480.4, 688.2, 461.8};
  double weighted = 0;
  for (int i = 0; i < 3; ++i) weighted += fmax[i] * g.moment_arm[i][13];
  EXPECT_GT(weighted / (fmax[0] + fmax[1] + fmax[2]), 0.0335);
}

// Rajagopal2016.osim at hip_flexion_r 0, 5, ..., 100 deg with everything else at zero, the poses
// of the tables verify holds: check(model, evaluated workspace, hip coordinate, step).
void at_rajagopal_hip_poses(const std::function<void(const Model&, const PoseWorkspace&, int, int)>& check) {
  const Model m = read_osim_file((test::reference_models_dir() / "Rajagopal2016.osim").string());
  PoseWorkspace ws = make_pose_workspace(m);
  const int hip = m.find_coordinate("hip_flexion_r");
  for (int k = 0; k < kRajagopalGluteusSteps; ++k) {
    ws.kin.q.assign(m.coordinates.size(), 0.0);
    ws.kin.q[hip] = 5.0 * k * M_PI / 180.0;
    apply_couplers(m, ws.kin.q);
    evaluate_pose(m, ws);
    check(m, ws, hip, k);
  }
}

TEST(Verification, RajagopalGluteusTableIsWhatThePublicModelGives) {
  // The table verify compares with, recomputed from Rajagopal2016.osim: hip_flexion_r 0-100 deg in
  // 5 deg steps, everything else at zero; the table holds 0.01 mm.
  TRUNKFES_REQUIRE_REFERENCE("Rajagopal2016.osim");
  const char* names[3] = {"glmax1_r", "glmax2_r", "glmax3_r"};
  at_rajagopal_hip_poses([&](const Model& m, const PoseWorkspace& ws, int hip, int k) {
    for (int i = 0; i < 3; ++i) {
      const int mi = m.find_muscle(names[i]);
      ASSERT_GE(mi, 0);
      EXPECT_NEAR(-1000.0 * ws.geometry.moment_arm(mi, hip), kRajagopalGluteusMomentArmMm[i][k], 0.006)
          << names[i] << " " << 5 * k;
      if (k == 0) {
        EXPECT_NEAR(m.muscles[mi].max_isometric_force, kRajagopalGluteusMaxForce[i], 0.01);
      }
    }
  });
}

TEST(Verification, IliopsoasOperatingLengthFollowsRajagopal) {
  // The iliopsoas in sitting works where Rajagopal et al. 2016's does (its
  // fibres from Ward et al. 2009): IL+PM, each weighted by its own model's Fmax, within 0.05 of
  // optimal at every 5 deg of hip flexion 55-85 deg; each part on the ascending limb there.
  const IliopsoasOperatingLength& g = literature_report().iliopsoas_length;
  ASSERT_EQ(g.hip_deg.size(), static_cast<std::size_t>(kRajagopalGluteusSteps));
  EXPECT_LE(std::abs(g.worst_difference[2]), 0.05);
  EXPECT_GE(g.shortest_seated, 0.5);
  EXPECT_LE(g.longest_seated, 1.05);
  // Hip flexors over one joint: the fibres shorten all the way as the hip flexes.
  for (int i = 0; i < 3; ++i)
    for (std::size_t k = 1; k < g.hip_deg.size(); ++k) EXPECT_LT(g.fiber_length[i][k], g.fiber_length[i][k - 1]) << i << " " << k;
  // The weighted curve lies between its parts.
  for (std::size_t k = 0; k < g.hip_deg.size(); ++k) {
    EXPECT_GE(g.fiber_length[2][k], std::min(g.fiber_length[0][k], g.fiber_length[1][k]));
    EXPECT_LE(g.fiber_length[2][k], std::max(g.fiber_length[0][k], g.fiber_length[1][k]));
  }
}

TEST(Verification, IliopsoasOperatingLengthCheckFailsForAShortPsoas) {
  // A psoas tendon 4 cm longer (fibres 0.29 of optimal shorter) puts IL+PM about 0.18 off: the
  // check must say miss.
  Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  const StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  for (const char* n : {"PM_r", "PM_l"}) m.muscles[static_cast<std::size_t>(m.find_muscle(n))].tendon_slack_length += 0.04;
  const VerificationReport r = verify_seated_model(m, make_study_setup(m, study));
  EXPECT_LT(r.iliopsoas_length.worst_difference[2], -0.1);
  bool found = false;
  for (const auto& c : r.checks)
    if (c.quantity == "iliopsoas operating length, hip flexion 55-85 deg") {
      found = true;
      EXPECT_FALSE(c.pass);
    }
  EXPECT_TRUE(found);
}

TEST(Verification, RajagopalIliopsoasTableIsWhatThePublicModelGives) {
  // The table verify compares with, recomputed from Rajagopal2016.osim (rigid tendon): hip_flexion_r
  // 0-100 deg in 5 deg steps, everything else at zero; the table holds 4 decimals.
  TRUNKFES_REQUIRE_REFERENCE("Rajagopal2016.osim");
  const char* names[2] = {"iliacus_r", "psoas_r"};
  at_rajagopal_hip_poses([&](const Model& m, const PoseWorkspace& ws, int, int k) {
    for (int i = 0; i < 2; ++i) {
      const int mi = m.find_muscle(names[i]);
      ASSERT_GE(mi, 0);
      const double l =
          musculotendon_state(m.muscles[static_cast<std::size_t>(mi)], ws.geometry.length[static_cast<std::size_t>(mi)])
              .normalized_fiber_length;
      EXPECT_NEAR(l, kRajagopalIliopsoasFiberLength[i][k], 5.01e-5) << names[i] << " " << 5 * k;
      if (k == 0) {
        EXPECT_NEAR(m.muscles[static_cast<std::size_t>(mi)].max_isometric_force, kRajagopalIliopsoasMaxForce[i], 0.01);
      }
    }
  });
}

TEST(Verification, LiteratureProfileIsWhereTheStrengthFitsPutIt) {
  // The literature profile is verify's fits on the Table 1 model, so refitting the profiled model
  // changes nothing: tendon slack length change 0 on the 0.25 cm grid, specific-tension scales 1
  // within the rounding of the tensions to 0.5 N/cm^2.
  for (const HipStrengthFit* f : {&literature_report().hip_extensor_fit, &literature_report().hip_flexor_fit}) {
    EXPECT_EQ(f->tendon_change_m, 0.0);
    EXPECT_NEAR(f->force_scale, 1.0, 0.005);
    EXPECT_LT(f->worst_sd, 1.0);  // and the fit is within 1 SD everywhere 56-85 deg
  }
  EXPECT_NEAR(literature_report().trunk_fit.extensor_scale, 1.0, 0.005);
  EXPECT_NEAR(literature_report().trunk_fit.flexor_scale, 1.0, 0.025);
  // And on the Table 1 model the hip fits ask for exactly the profile's changes (the hip fits do
  // not depend on the seated pelvis): G1-G3 tendons +2.75 cm and x57.5/32; IL, PM -1.5 cm and
  // x51.5/50; the back extensors x72/57.6.
  EXPECT_DOUBLE_EQ(report().hip_extensor_fit.tendon_change_m, 0.0275);
  EXPECT_NEAR(report().hip_extensor_fit.force_scale, 57.5 / 32.0, 0.005);
  EXPECT_DOUBLE_EQ(report().hip_flexor_fit.tendon_change_m, -0.015);
  EXPECT_NEAR(report().hip_flexor_fit.force_scale, 51.5 / 50.0, 0.005);
  EXPECT_NEAR(report().trunk_fit.extensor_scale, 72.0 / 57.6, 0.005);
}

TEST(Verification, MagnitudesAreAssertedForTheLiteratureProfileOnly) {
  // Table 1's strengths were tuned by the reference study to other data: against current young
  // adults they are reported, not asserted; the literature profile's are asserted.
  const char* magnitudes[] = {"maximum lumbar extension moment about L5-S1, trunk flexion 20/40/60 deg",
                              "lumbar extension/flexion strength ratio at neutral sitting",
                              "iliopsoas operating length, hip flexion 55-85 deg"};
  for (const char* q : magnitudes) {
    int seen = 0;
    for (const auto& c : report().checks)
      if (c.quantity == q) {
        EXPECT_TRUE(c.reported) << q;
        ++seen;
      }
    for (const auto& c : literature_report().checks)
      if (c.quantity == q) {
        EXPECT_FALSE(c.reported) << q;
        EXPECT_TRUE(c.pass) << q;
        ++seen;
      }
    EXPECT_EQ(seen, 2) << q;
  }
  // Table 1's hip extensors are far weaker than young men's (x0.56 of the fit), so the magnitudes miss.
  EXPECT_FALSE(report().strength.hip_extension.within_spread);
  // Waters et al.'s moment at 90 deg hip flexion lies beyond the reference model, and beyond this one.
  for (const auto& c : report().checks)
    if (c.quantity.rfind("maximum hip extension moment at 90 deg hip flexion", 0) == 0) {
      EXPECT_FALSE(c.reported);
      EXPECT_TRUE(c.pass) << c.model << " vs " << c.published;
    }
}

TEST(Verification, StrengthMagnitudesWithinThePublishedSpread) {
  // Non-disabled, full activation. Both hips within 1 SD of Anderson et al. 2007
  // (young men) over hip flexion 56-85 deg; lumbar extension within 30 % of Chaffin et al. 1999 at
  // 20/40/60 deg; extension/flexion ratio at neutral sitting within 1 SD of Kocjan & Sarabon 2014.
  EXPECT_TRUE(literature_report().strength.hip_extension.within_spread);
  EXPECT_TRUE(literature_report().strength.hip_flexion.within_spread);
  EXPECT_TRUE(literature_report().strength.lumbar_extension.within_spread);
  EXPECT_NEAR(literature_report().strength.neutral_ratio, 2.1, 0.4);
  // ES magnitude at L5-S1 within the imaging band, 5-7 cm.
  EXPECT_GE(literature_report().es_moment_arms.extension_at_neutral.front(), 0.05);
  EXPECT_LE(literature_report().es_moment_arms.extension_at_neutral.front(), 0.07);
}

TEST(Verification, NominalGravityReportFollowsTheModel) {
  // Recomputed independently from the bodies: HAT = every body but the legs;
  // the pelvic tilt is the angle from vertical of the hip axis -> L5-S1 line at nominal.
  const Model m = read_osim_file(std::string(TRUNKFES_MODELS_DIR) + "/seated_trunk_hip.osim");
  double legs = 0;
  for (const Body& b : m.bodies)
    if (b.name.rfind("femur", 0) == 0 || b.name.rfind("tibia", 0) == 0 || b.name.rfind("patella", 0) == 0) legs += b.mass;
  EXPECT_NEAR(report().nominal_gravity.hat_mass_fraction, 1.0 - legs / m.total_mass(), 1e-12);
  const double tilt =
      std::atan2(-report().nominal_gravity.l5s1_from_hip.x(), report().nominal_gravity.l5s1_from_hip.y()) * 180 / M_PI;
  EXPECT_NEAR(report().nominal_gravity.pelvic_tilt_deg, tilt, 1e-9);
  EXPECT_NEAR(report().nominal_gravity.l5s1_from_hip.norm(), 0.121, 0.001);  // the pelvis geometry does not depend on the seat
  // Dempster's HAT fraction (Winter): 0.678.
  EXPECT_NEAR(report().nominal_gravity.hat_mass_fraction, 0.678, 0.01);
}

TEST(Verification, Anderson2007HipMomentReproducesItsTable) {
  // Anderson, Madigan & Nussbaum 2007 Table 3 (young men) scaled to 80.8 kg x 1.75 m, both hips: the
  // values tabulated independently (extension at 56/64/81/85 deg, flexion at 56/64/81/90
  // deg, N m, rounded to 1 N m), and the +-1 SD band at 64 deg (306-574 N m).
  const double ext[4][2] = {{56, 446}, {64, 440}, {81, 400}, {85, 386}};
  const double flex[4][2] = {{56, 200}, {64, 174}, {81, 113}, {90, 79}};
  for (const auto& [deg, published] : ext)
    EXPECT_NEAR(2 * anderson2007_hip_moment(HipMoment::Extension, deg * M_PI / 180, 80.8, 1.75), published, 1.0) << deg;
  for (const auto& [deg, published] : flex)
    EXPECT_NEAR(2 * anderson2007_hip_moment(HipMoment::Flexion, deg * M_PI / 180, 80.8, 1.75), published, 1.0) << deg;
  EXPECT_NEAR(2 * anderson2007_hip_moment(HipMoment::Extension, 64 * M_PI / 180, 80.8, 1.75, -1.0), 306, 1.0);
  EXPECT_NEAR(2 * anderson2007_hip_moment(HipMoment::Extension, 64 * M_PI / 180, 80.8, 1.75, 1.0), 574, 1.0);
  EXPECT_EQ(anderson2007_hip_moment(HipMoment::Flexion, 3.0, 80.8, 1.75), 0.0);  // past the cosine's zero: no strength
}

TEST(Verification, StrengthVerdictsFollowTheirNumbers) {
  // Each magnitude verdict is what its curves say: within the published spread at every checked
  // angle, and the ratio range is the model/published range over those angles.
  auto check = [](const StrengthComparison& c, double from, double to, double relative) {
    bool within = true;
    double lo = 1e300, hi = -1e300;
    int n = 0;
    for (std::size_t i = 0; i < c.angle_deg.size(); ++i) {
      if (c.angle_deg[i] < from || c.angle_deg[i] > to) continue;
      const double tol = c.published_sd.empty() ? relative * c.published[i] : c.published_sd[i];
      within = within && std::abs(c.model[i] - c.published[i]) <= tol;
      lo = std::min(lo, c.model[i] / c.published[i]);
      hi = std::max(hi, c.model[i] / c.published[i]);
      ++n;
    }
    EXPECT_GT(n, 0);
    EXPECT_EQ(c.within_spread, within);
    EXPECT_DOUBLE_EQ(c.ratio_min, lo);
    EXPECT_DOUBLE_EQ(c.ratio_max, hi);
  };
  check(report().strength.hip_extension, 56, 85, 0);
  check(report().strength.hip_flexion, 56, 85, 0);
  check(report().strength.lumbar_extension, 20, 60, 0.3);
  ASSERT_EQ(report().strength.hip_extension.angle_deg.size(), 101u);  // 0-100 deg, 1 deg steps
  EXPECT_DOUBLE_EQ(report().strength.neutral_ratio,
                   report().strength.neutral_extension_moment / report().strength.neutral_flexion_moment);
}

TEST(Verification, ReportHasEveryCheckAndFigure) {
  // 19 criteria and 17 reported lines for the Table 1 strengths (the five magnitudes of current
  // young adults and the calibrated pelvic tilt reported); the literature profile asserts the
  // magnitudes and reports Waters' 90 deg moment instead.
  EXPECT_EQ(report().checks.size(), 36u);
  int reported = 0;
  for (const auto& c : report().checks) reported += c.reported;
  EXPECT_EQ(reported, 17);
  reported = 0;
  for (const auto& c : literature_report().checks) reported += c.reported;
  EXPECT_EQ(literature_report().checks.size(), 36u);
  EXPECT_EQ(reported, 13);
  EXPECT_EQ(report().figures.size(), 14u);
  for (const auto& f : report().figures) EXPECT_FALSE(f.plot.series.empty()) << f.name;
}

}  // namespace
}  // namespace trunkfes
