// Verification of a seated trunk-hip model against the published data of
// the published data, as the reference study checked its own model. Computes the
// curves (for figures) and the checks (quantity, published value, model
// value, tolerance, verdict). Strength is non-disabled (full Fmax).
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <trunkfes/model/model.hpp>
#include <trunkfes/report/plot.hpp>
#include <trunkfes/study/seated_statics.hpp>

namespace trunkfes {

struct VerificationCheck {
  VerificationCheck(std::string q, std::string pub, std::string mod, std::string tol, bool passes, bool note = false)
      : quantity(std::move(q)),
        published(std::move(pub)),
        model(std::move(mod)),
        tolerance(std::move(tol)),
        pass(passes),
        reported(note) {}
  std::string quantity;
  std::string published;  // the published value or range, with its source
  std::string model;      // what the model gives
  std::string tolerance;  // the criterion asserted
  bool pass = false;
  bool reported = false;  // shown for information, not a criterion (not counted)
  // A miss accepted by a recorded decision, with why: still shown as a miss, but it does not make
  // `verify` fail. Empty: a miss fails.
  std::string accepted_miss;
  bool fails() const { return !reported && !pass && accepted_miss.empty(); }
};

struct VerificationFigure {
  std::string name;  // file stem
  LinePlot plot;
};

// The lumbar strength criteria (about L5-S1, seated) with one segment's tendon slack length changed
// (its fibres shorter, +, or longer, -, by that length at every posture).
struct StrengthSensitivity {
  std::vector<double> tendon_change_m, upright_fiber_length;  // normalised fibre length at the upright posture
  std::vector<double> flexion_peak_deg, extension_peak_deg, ratio_gain, ratio_r2;
};

// A maximum isometric moment against angle, the model's next to a published mean with its spread,
// over the angles where the criterion is asserted (N m; angles in degrees).
struct StrengthComparison {
  std::vector<double> angle_deg, model, published, published_sd;
  double ratio_min = 0, ratio_max = 0;  // model / published over the checked angles
  bool within_spread = false;           // |model - published| <= its tolerance at every checked angle
};

// Rajagopal et al. 2016's gluteus maximus (glmax1-3, right side), hip extension moment arm (mm)
// against hip flexion 0, 5, ..., 100 deg with the other coordinates at zero, computed with trunkfes
// on the public model file (Rajagopal2016.osim, opensim-models; a test recomputes them when
// ../shared has it). The wrapped paths the seated model's gluteus maximus is compared with.
inline constexpr int kRajagopalGluteusSteps = 21;
extern const double kRajagopalGluteusMomentArmMm[3][kRajagopalGluteusSteps];
inline constexpr double kRajagopalGluteusMaxForce[3] = {983.78, 1406.05, 947.75};  // N, glmax1-3

// Rajagopal et al. 2016's iliacus and psoas (right side), normalized fibre length (rigid tendon)
// against hip flexion 0, 5, ..., 100 deg with the other coordinates at zero, computed with trunkfes
// on the same public model (a test recomputes them); the model's architecture is Ward et al. 2009's
// cadaver data. The operating lengths the seated model's IL and PM are compared with.
extern const double kRajagopalIliopsoasFiberLength[2][kRajagopalGluteusSteps];
inline constexpr double kRajagopalIliopsoasMaxForce[2] = {1021.14, 1426.79};  // N, iliacus, psoas

// The iliopsoas operating length in sitting: IL, PM and the two together (weighted by each model's
// own Fmax), normalized fibre length at the Rajagopal table's angles (right side, seated knee).
// (NOLINT: clang-tidy 14 reports the implicit copy constructor's loop index over the arrays.)
struct IliopsoasOperatingLength {                  // NOLINT(bugprone-reserved-identifier)
  std::vector<double> hip_deg;                     // 0, 5, ..., 100
  std::vector<double> fiber_length[3];             // IL, PM, Fmax-weighted IL+PM (of optimal)
  double worst_difference[3] = {0, 0, 0};          // model - Rajagopal of largest size, seated range (signed)
  double shortest_seated = 0, longest_seated = 0;  // IL and PM over the seated range (of optimal)
};

// The seated model's gluteus maximus paths: G1-G3 hip extension moment arms (m, right side, seated
// knee) at the angles of the Rajagopal table, and what the wrap objects do over 0-100 deg.
struct GluteusMaximusPaths {                    // NOLINT(bugprone-reserved-identifier): as above
  std::vector<double> hip_deg;                  // 0, 5, ..., 100
  std::vector<double> moment_arm[3];            // G1, G2, G3 (m, extension positive)
  double worst_difference[3] = {0, 0, 0};       // |model - Rajagopal| over the checked range (m)
  double min_moment_arm_to_100 = 0;             // smallest G1-G3 extension moment arm, 0-100 deg (m)
  bool wraps_constant_in_seated_range = false;  // no wrap switches on or off at 1 deg steps 56-85
  double worst_length_mismatch = 0;             // max |dL + r dtheta| per 1 deg step, 0-100 deg (m): a jump shows here
};

// The reference study's tuning step for one hip muscle group, as the reference study did it: the
// tendon slack length change (common to `tendon_segments`, both sides; + = fibres shorter) and the
// specific-tension scale (common to `force_segments`) that best fit Anderson et al. 2007's mean
// over the checked hip range, weighted by 1/SD^2. The change is searched on a 0.25 cm grid over
// -6..6 cm; for each, the scale is the weighted least-squares one. On a model already tuned this
// way the fit gives 0 cm and a scale of 1.
struct HipStrengthFit {
  std::vector<std::string> tendon_segments, force_segments;
  double tendon_change_m = 0, force_scale = 1;
  double rms_sd = 0, worst_sd = 0;  // misfit of the best, in published SDs, over the range
  double rms_sd_unchanged = 0;      // misfit with no change at all
};

// The same step for the trunk, about L5-S1 in the seated posture: the back extensors' specific
// tension scale that best fits Chaffin et al. 1999's extension strengths at 20, 40, 60 deg trunk
// flexion (least squares of the relative error), then the abdominals' scale that gives Kocjan &
// Sarabon 2014's extension/flexion ratio of 2.1 at neutral sitting. (Their tendon slack lengths
// are not fitted: ES's is set by its source fascicles' operating point, the abdominals' by the reference study's
// optimal length at neutral.)
struct TrunkStrengthFit {
  std::vector<std::string> extensor_segments{"ES", "LD1", "LD2", "QL"}, flexor_segments{"RA", "EO", "IO"};
  double extensor_scale = 1, flexor_scale = 1;
};

// The hip moment arms at the seated knee angle, 0-120 deg hip flexion (m, right side).
struct HipMomentArms {
  double semimembranosus_max = 0, semitendinosus_max = 0, hamstring_max = 0;  // extension
  double iliopsoas_min = 0, iliopsoas_max = 0;                                // flexion, IL and PM over 0-90 deg
};

// The erector spinae's moment arms per lumbar level (L5-S1 first).
struct ErectorSpinaeMomentArms {
  std::vector<std::string> levels;   // L5_S1, L4_L5, ..., T12_L1
  std::vector<double> change_at_45;  // extension moment arm, neutral to 45 deg trunk flexion (-0.1 = fell 10 %)
  // At the neutral posture (m): extension, and lateral bend towards its own side.
  std::vector<double> extension_at_neutral, lateral_at_neutral;
};

// The shape of the maximum trunk moments against trunk angle -20..50 deg (Keller & Roy 2002's
// criteria): the angles of the peaks (deg), ratio(+50)/ratio(-20) of extension over flexion and
// the R^2 of a line through the ratio.
struct TrunkStrengthShape {
  double flexion_peak_deg = 0, extension_peak_deg = 0, ratio_gain = 0, ratio_r2 = 0;
};

// The Keller & Roy criteria against ES and psoas tendon changes of -4..4 cm (0 in the middle), the
// pair meeting all three with the psoas change nearest zero, then the ES change (NaN: none), and
// specific tensions of ES, RA, EO, IO and PM over 22-100 N/cm^2 (11 levels each, current paths):
// how many combinations put both peaks, and all three criteria, in range, and the largest ratio gain.
struct KellerRoySensitivity {
  StrengthSensitivity es, psoas;
  double es_tendon_change_m = std::nan(""), psoas_tendon_change_m = std::nan("");
  int specific_tension_combinations = 0, specific_tension_both_peaks = 0, specific_tension_all_three = 0;
  double specific_tension_best_gain = 0;
};

// Strength magnitudes (non-disabled, full activation): both hips at the seated knee angle against
// Anderson et al. 2007 (young men, within 1 SD over the seated hip range); the lumbar extension
// moment about L5-S1 against Chaffin et al. 1999 at 20, 40 and 60 deg trunk flexion; at neutral
// sitting (N m) the extension and flexion moments and their ratio (Kocjan & Sarabon 2014), lateral
// bend and axial twist (one direction, reported).
struct StrengthMagnitudes {
  StrengthComparison hip_extension, hip_flexion, lumbar_extension;
  double neutral_extension_moment = 0, neutral_flexion_moment = 0, neutral_ratio = 0;
  double neutral_lateral_bend_moment = 0, neutral_axial_twist_moment = 0;
};

// What gravity asks at nominal: mass fractions, mass centres relative to the
// joints (m; x anterior, y up, in the gravity frame), the pelvic tilt (deg) of the nominal posture:
// the angle from vertical of the line from the hip axis to the L5-S1 joint centre, positive with
// the sacrum behind the hips (radiographic "pelvic tilt", to the S1 endplate's midpoint); gravity's
// moments (N m, flexing +).
struct NominalGravity {
  double hat_mass_fraction = 0, above_l5s1_mass = 0;
  Vec3 hat_com_from_hip = Vec3::Zero(), above_l5s1_com_from_l5s1 = Vec3::Zero(), l5s1_from_hip = Vec3::Zero();
  double pelvic_tilt_deg = 0, hip_moment = 0, l5s1_moment = 0;
};

// The hip extension strength curves' peaks (deg hip flexion) with the knee at 120 deg and extended.
struct HipStrengthPeaks {
  double extension_peak_deg_knee120 = 0, extension_peak_deg_knee0 = 0;
};

// Non-disabled strength (full Fmax, non-disabled hip passive moments), every segment its own channel,
// over the reference grid (pitch -25..55, roll 0..20, 1 deg): fraction feasible and the extent of the
// feasible region connected to the nominal posture (deg).
struct NonDisabledRegion {
  double feasible_fraction = 0, max_flexion_deg = 0, max_extension_deg = 0, max_lateral_deg = 0;
};

// What checks add to a report, in the order shown.
struct VerificationFindings {
  std::vector<VerificationCheck> checks;
  std::vector<VerificationFigure> figures;
};

// Every family of checks: its numbers (SI units: m, N m; degrees for angles) for tests and
// callers; its checks and figures in `checks` and `figures`, family after family.
struct VerificationReport : VerificationFindings {
  HipMomentArms hip_moment_arms;
  ErectorSpinaeMomentArms es_moment_arms;
  std::array<double, 3> psoas_l5s1_moment{};   // N m, one side, full activation: extended, erect, flexed
  TrunkStrengthShape lumbar_strength_shape;    // about L5-S1, seated hips
  TrunkStrengthShape hip_axis_strength_shape;  // about the hip axis, standing hips (reported)
  KellerRoySensitivity keller_roy_sensitivity;
  GluteusMaximusPaths gluteus_maximus;
  IliopsoasOperatingLength iliopsoas_length;
  StrengthMagnitudes strength;
  HipStrengthFit hip_extensor_fit, hip_flexor_fit;
  TrunkStrengthFit trunk_fit;
  NominalGravity nominal_gravity;
  HipStrengthPeaks hip_strength_peaks;
  double specific_tension_min = 0, specific_tension_max = 0;  // N/cm^2 over the segments, Fmax / Table 1 PCSA
  NonDisabledRegion non_disabled;
};

// The study's [calibration] targets (the reference study's headline results) at the study's own
// settings, as checks appended to `rep` (SCI strength, the study's grid), and the reference
// study's finding that tying RA to the obliques (case 7) holds fewer postures than the obliques
// alone (case 8) when both cases are in the study. Nothing is added without a [calibration]
// section. `threads` as run_study.
struct StudyDefinition;
void add_headline_checks(const Model& model, const StudyDefinition& study, VerificationFindings& rep, int threads = 0);

struct VerificationSettings {
  // Postures for the psoas moments of Bogduk et al. (1992): total lumbar flexion (deg), standing hip.
  double psoas_extended_deg = -20.0, psoas_erect_deg = 0.0, psoas_flexed_deg = 50.0;
  // The subject Anderson et al. 2007's normalised strengths are scaled to (moment = coefficient x
  // body mass x stature x g): the model's own mass and an average adult male stature.
  double subject_height_m = 1.75;
  // Hip flexion range (deg) over which the hip strength magnitudes are asserted: the seated range.
  double hip_check_from_deg = 56.0, hip_check_to_deg = 85.0;
};

// Anderson, Madigan & Nussbaum 2007 (J Biomech 40:3105-13), Table 3, young men (18-25 years):
// maximum isometric hip extension (or flexion) moment of ONE hip, N m, at a hip flexion angle
// (radians, flexion positive), T = C1 m h g cos(C2 (theta - C3)), zero where the cosine is
// negative; `sd` = +-1 moves C1 by its standard deviation.
enum class HipMoment { Extension, Flexion };
double anderson2007_hip_moment(HipMoment which, double hip_flexion_rad, double mass_kg, double height_m, double sd = 0.0);

// The model must have the seated model's coordinates and muscle names (Lambrecht et al.
// 2009's Table 1 segments with _r/_l); throws InputError naming what is missing.
// `setup` says how postures map to the model (the reference study's [seated]).
VerificationReport verify_seated_model(const Model& model, const SeatedSetup& setup, const VerificationSettings& settings = {});

}  // namespace trunkfes
