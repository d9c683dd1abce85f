// The study file (TOML): model, subject settings, how a posture maps to the
// model's coordinates, the posture grid, the hand load, the muscle segments
// and the cases. Unknown keys, unknown segment or muscle names, empty or
// reversed grids are errors naming the file, the key and the line.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>
#include <trunkfes/optimization/recruitment.hpp>

#include <trunkfes/model/error.hpp>
#include <trunkfes/study/seated_statics.hpp>

namespace trunkfes {

class StudyFileError : public FileError {
 public:
  using FileError::FileError;
};

struct GridAxis {
  double from_deg = 0, to_deg = 0, step_deg = 1;
  // from, from + step, ... up to to (empty when to < from). InputError for a step that is not
  // positive, a non-finite bound, or more than 100000 values (the study file's limit).
  std::vector<double> values_deg() const;
};

struct CaseDefinition {
  int id = 0;
  std::string name;
  std::vector<std::vector<std::string>> channels;  // segment names tied per channel (each side its own channel)
};

// The scores `trunkfes select` ranks channel sets by (every one is reported, whichever ranks).
// robust_feasible: the postures held in at least [robustness] probability of [select]
// robust_samples samples (% of case 1's nominal postures).
enum class SelectScore { Feasible, Flexion, Extension, LateralBend, LoadAtNominal, RobustFeasible };
inline constexpr const char* kSelectScoreNames[6] = {"feasible",     "flexion",         "extension",
                                                     "lateral_bend", "load_at_nominal", "robust_feasible"};

// [select]: the channel-set search (trunkfes select; study/select.hpp).
struct SelectDefinition {
  bool present = false;  // the study file has a [select] section
  // Candidate channels, each the segments one electrode drives (one channel per side); empty: every
  // channel the study's cases use and every segment alone.
  std::vector<std::vector<std::string>> candidates;
  int min_per_side = 4, max_per_side = 4;                    // channels per side ("channels_per_side = 4" or "3..6")
  bool symmetric = true;                                     // the same channels on every side
  std::vector<std::vector<std::string>> required, excluded;  // channels every set has / no set has
  // The objective: a weighted sum of scores (weights >= 0; a single score has weight 1), or, when
  // `lexicographic` is not empty, those scores in order.
  std::vector<std::pair<SelectScore, double>> weights = {{SelectScore::Feasible, 1.0}};
  std::vector<SelectScore> lexicographic;
  int top = 20;  // sets listed as the top in ranking.json
  // > 0: every set also gets robust_feasible over the first this many of [robustness]'s samples
  // (each sample a search of its own: the time grows about this many times).
  long robust_samples = 0;
};

// [robustness] (study/robustness.hpp): the uncertain parameters of `trunkfes robustness`.
enum class UncertainKind {
  Strength,          // stimulated maximum force / Fmax of the muscles (replaces subject.stimulated_force_factor)
  MomentArm,         // a scale on the muscles' moment arms
  Mass,              // a scale on the bodies' masses
  MassCenterHeight,  // a shift (m) of the bodies' centres of mass along their own y axis
  HandLoadPosition,  // a shift (m) of the hand load points along an axis of their bodies
};
inline constexpr const char* kUncertainKindNames[5] = {"strength", "moment_arm", "mass", "mass_center_height",
                                                       "hand_load_position"};
enum class Distribution { Uniform, Normal };
// Which muscles or bodies share one draw: each its own, each segment its own (both sides), each
// channel of the case its own, or one for all.
enum class DrawPer { Each, Segment, Channel, All };
struct UncertainParameter {
  std::string name;  // as reported (default: the kind)
  UncertainKind kind = UncertainKind::Strength;
  std::vector<std::string> segments;  // strength, moment_arm: empty = every segment of the study
  std::vector<std::string> bodies;    // mass, mass_center_height: empty = every body but ground
  double low = 0, high = 0;           // the interval (a normal distribution is truncated to it)
  Distribution distribution = Distribution::Uniform;
  double mean = 0, sd = 0;  // normal: default the interval's middle and a quarter of its width
  DrawPer per = DrawPer::All;
  int axis = 0;  // hand_load_position: 0 x, 1 y, 2 z of the hand point's body
};
struct RobustnessDefinition {
  bool present = false;
  long samples = 1000;
  std::uint64_t seed = 1;
  std::vector<int> cases;    // empty: the excitation-map cases
  double probability = 0.9;  // "robust": held in at least this share of the samples
  std::vector<UncertainParameter> parameters;
};

// [controller] (controller/controller.hpp): how a channel's excitation becomes a
// stimulus, its recruitment curve (activation against pulse width; the runtime's
// trunkfes_recruitment_curve, runtime/trunkfes_controller.h).
enum class RecruitmentShape { Linear, Smooth };
inline constexpr const char* kRecruitmentShapeNames[2] = {"linear", "smooth"};
struct RecruitmentCurve {
  RecruitmentShape shape = RecruitmentShape::Linear;
  double threshold_us = 20.0, saturation_us = 200.0;  // 0 <= threshold < saturation
};
struct ControllerDefinition {
  RecruitmentCurve recruitment;  // every channel's, unless listed below
  // [[controller.channel]]: a channel by its name in the cases ("ES_r", "EO+IO_l") and its curve.
  std::vector<std::pair<std::string, RecruitmentCurve>> channels;
  // The curve of the channel named so: its own or the default.
  const RecruitmentCurve& curve_of(const std::string& channel) const;
};

// The feedback law, on the posture as a pelvis and a thorax sensor measure it: each equilibrium
// DOF's error e from the desired posture's DOF angles (the study's posture mapping, its
// pelvic-lumbar split and no twist) asks for the acceleration of a damped oscillator back to it,
// w^2 e + 2 zeta w e' (w = 2 pi f), with the pitch loop's f and zeta on the DOFs trunk pitch moves
// (pelvic and lumbar pitch) and the roll loop's on those roll moves (twist is left to its passive
// stiffness); the DOFs' mass matrix makes it a corrective generalized force (a PD whose gains
// scale with the inertia each DOF moves: the lumbosacral angle carries the whole coupled lumbar
// chain), and the channels make that force from the table's excitations (allocate_feedback in
// closed_loop.cpp). Feedback on trunk pitch alone cannot hold the trunk: the pelvis and lumbar
// spine then fold against each other unseen (the fastest open-loop mode). The defaults come from
// a scan of case 8 (docs/simulation.md).
struct FeedbackGains {
  double pitch_frequency_hz = 2.0, pitch_damping_ratio = 1.0;
  double roll_frequency_hz = 2.0, roll_damping_ratio = 1.0;
};

struct ClosedLoopSettings {
  double controller_period = 0.02;  // s: the controller's update interval (50 Hz)
  FeedbackGains gains;
  bool feedback = true;  // false: the table's feedforward alone (open loop)
  // Fell: the trunk's pitch or roll more than this from the desired posture (rad).
  double fall_limit = 0.5235987755982988;  // 30 deg
};

// [simulation]: the closed loop's controller and the dynamics' settings the study file gives.
struct SimulationDefinition {
  ClosedLoopSettings closed_loop;
  double dof_damping = 0.0;                                   // N m s / rad
  double activation_time = 0.015, deactivation_time = 0.060;  // s
  // How the coupled lumbar levels carry load in motion (CoupledLevels, seated_dynamics.hpp):
  // false, "tissue" (the statics' assumption); true, "rigid" (workless couplers).
  bool rigid_coupled_levels = false;
};

// [calibration] (study/calibration.hpp): the unpublished settings scanned, the published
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
struct CalibrationDefinition {
  bool present = false;
  std::vector<CalibrationUnknown> unknowns;
  std::vector<CalibrationTarget> targets;
  // Settings the reference study fixes: (setting, delta) whose effect is reported, not fitted.
  std::vector<std::pair<std::string, double>> confirm;
};

struct StudyDefinition {
  std::string file;  // the study file
  std::string name;
  std::string model_path;  // resolved against the study file's folder
  SubjectSettings subject;
  std::string hip_passive = "sci";
  SeatedSetupSettings seated;  // [seated]: how a posture maps to the model, and the equilibrium DOFs
  GridAxis pitch, roll;
  std::vector<std::string> sides = {"r", "l"};  // [study] sides: each segment is one channel per side
  // [study] criterion: "sum_of_squares" (SPEC's, the default), "sum_of_cubes" or "min_max"
  RecruitmentCriterion criterion = RecruitmentCriterion::SumOfSquares;
  // segment -> muscle names or patterns ("*" any characters; "{side}" becomes each side)
  std::map<std::string, std::vector<std::string>> segments;
  std::vector<std::string> segment_order;
  std::vector<CaseDefinition> cases;
  // [outputs]
  std::vector<int> excitation_map_cases = {8, 12};  // cases whose channel excitation maps are drawn
  bool figures = true;                              // PNG/SVG figures and index.html
  // The criteria the excitation-map cases are also solved under, set beside the study's own:
  // criteria.csv, side-by-side and difference maps, a section of the report.
  std::vector<RecruitmentCriterion> compare_criteria;
  // The cases whose hand-force polytopes are mapped over the grid (hand_force.hpp), and
  // the postures (trunk pitch, roll; deg) their 3D polytopes are found at.
  std::vector<int> hand_force_cases;
  std::vector<std::pair<double, double>> hand_force_postures_deg = {{0.0, 0.0}};
  SelectDefinition select;
  RobustnessDefinition robustness;
  ControllerDefinition controller;
  SimulationDefinition simulation;
  CalibrationDefinition calibration;
};

StudyDefinition read_study_file(const std::string& path);
// The same from text; `path` names it in messages and anchors the model path.
StudyDefinition read_study_string(const std::string& text, const std::string& path);

}  // namespace trunkfes
