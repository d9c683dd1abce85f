// Calibration of what the reference study left unpublished (chiefly the pelvis's orientation at
// the nominal seated posture) against the only results it gives: the headline ranges and load
// (Lambrecht et al. 2009). Each unknown [subject] setting is scanned over its interval and the
// study's target cases are run at every value. The chosen value meets the most targets and, among
// those that do, comes closest to the targets it meets (least squares of residual / tolerance): a
// target that no value can meet together with the others is reported, not averaged into their
// answer. The scan shows what each target alone would accept: how well the targets pin the value
// down. Settings the reference study fixes are not fitted: their effect on every target is
// reported beside the unknowns' (sensitivity).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include <trunkfes/study/study.hpp>

namespace trunkfes {

// [calibration]: the unpublished settings scanned, the published
// headline results they are fitted to, and the fixed settings whose effect is reported beside.
enum class CalibrationQuantity { Flexion, Extension, LateralBend, LoadAtNominal, FeasiblePercent };
inline constexpr const char* kCalibrationQuantityNames[5] = {"flexion_deg", "extension_deg", "lateral_bend_deg",
                                                             "load_at_nominal_n", "feasible_percent"};
// The [subject] settings a calibration may scan or report: the seated pelvic tilt (deg), the
// femur and knee angles (deg), the lumbar-to-pelvic ratio, the stimulated force factor.
inline constexpr const char* kCalibrationSettingNames[5] = {"seated_pelvic_tilt_deg", "femur_angle_deg", "knee_flexion_deg",
                                                            "lumbar_to_pelvic_ratio", "stimulated_force_factor"};
struct CalibrationTarget {
  int case_id = 0;
  CalibrationQuantity quantity = CalibrationQuantity::Flexion;
  double value = 0;      // the published result (deg, N or %)
  double tolerance = 0;  // > 0, in the quantity's unit: within it the target is met
};
struct CalibrationUnknown {
  std::string setting;                // a [subject] setting (kCalibrationSettingNames)
  double from = 0, to = 0, step = 1;  // scanned from..to (to included when on the step)
  double sensitivity_delta = 1;       // the effect on each target is measured over +- this
};
struct CalibrationSettings {
  bool present = false;
  std::vector<CalibrationUnknown> unknowns;
  std::vector<CalibrationTarget> targets;
  // Settings the reference study fixes: (setting, delta) whose effect is reported, not fitted.
  std::vector<std::pair<std::string, double>> confirm;
};

// A setting's value in the study, and the study with it set; InputError for an unknown name.
double subject_setting(const StudySettings& study, const std::string& name);
void set_subject_setting(StudySettings& study, const std::string& name, double value);

// One value of one scan: what the target cases give.
struct CalibrationPoint {
  std::vector<double> unknowns;          // per unknown, in definition order
  std::vector<double> values;            // per target: the headline result
  std::vector<double> feasible_percent;  // per target case (CalibrationResult::cases): of case 1's
  double score = 0;                      // sum of (residual / tolerance)^2 over every target
  int met = 0;                           // targets within their tolerance
  double score_met = 0;                  // the same sum over the targets met
  bool all_within = false;               // every target within its tolerance
};

struct CalibrationSensitivity {
  std::string setting;
  bool fitted = false;         // an unknown (else a setting the reference study fixes)
  double delta = 0;            // the change the effect is measured over (+-delta, in the setting's unit)
  std::vector<double> effect;  // per target: (value(+delta) - value(-delta)) / (2 delta), per unit
};

// What each target alone admits along one unknown (the others at their chosen values).
struct TargetInterval {
  double low = 0, high = 0;  // the scanned values within tolerance (NaN when none); low..high may have gaps
  int admitted = 0;          // how many scanned values are within tolerance
};

struct CalibrationResult {
  std::vector<int> cases;              // the distinct target cases, ascending
  std::vector<CalibrationPoint> scan;  // every combination of the unknowns' values
  std::size_t chosen = 0;              // index into scan: the most targets met, then the least score_met (the first on a tie)
  std::vector<CalibrationSensitivity> sensitivity;    // the unknowns first, then the confirmed settings
  std::vector<std::vector<TargetInterval>> admitted;  // [unknown][target]
  std::vector<TargetInterval> all_admitted;           // per unknown: values meeting every target
  std::vector<TargetInterval> most_admitted;          // per unknown: values meeting as many as the chosen
  // Per target: the chosen value's result is the grid's own limit (the largest pitch, -pitch or
  // |roll| of the study's grid): the model's range reaches at least that far, maybe beyond.
  std::vector<bool> at_grid_edge;
};

// Whether a result meets a target: within its tolerance (a NaN result never does).
inline bool target_met(const CalibrationTarget& target, double value) {
  return std::abs(value - target.value) <= target.tolerance;
}

// The scan's points along unknown `u` with every other unknown at its chosen value, in scan order
// (indices into r.scan): the line each target's interval and the scan figure are read along.
std::vector<std::size_t> scan_line(const CalibrationResult& r, std::size_t u);

// The study with every unknown of `settings` at its chosen value.
StudySettings calibrated_study(const StudySettings& study, const CalibrationSettings& settings, const CalibrationResult& r);

// Runs the calibration `settings` on the study (InputError when it has no unknowns or targets, or
// an unknown or target that cannot be used): every scanned value is a study of its own, planned
// and run. `threads` as run_study. Deterministic whatever the thread count.
CalibrationResult calibrate(const Model& model, const StudySettings& study, const CalibrationSettings& settings, int threads);

// Where the hand load acts at the nominal posture, in the frame of the seat's gravity (m; x
// forward, y up, z right): the mean of the hand load points, from the joint centre of the
// equilibrium DOF with the hip passive model (the hip axis) and of the one with the lumbosacral
// flexion model (L5-S1). InputError when the setup has no hand points or lacks either DOF.
struct LoadPointPlacement {
  Vec3 from_hip_axis = Vec3::Zero(), from_l5s1 = Vec3::Zero();
};
LoadPointPlacement nominal_load_point_placement(const Model& model, const SeatedSetup& setup);

// Whether a range result is the grid's own limit (the largest pitch, -pitch or |roll| of the
// study's grid): the model then holds at least that, maybe more. False for other quantities.
bool at_grid_edge(const StudySettings& study, CalibrationQuantity quantity, double value);

// The headline result a target names, from one case's summary.
double headline_value(const CaseResult& result, CalibrationQuantity quantity);

}  // namespace trunkfes
