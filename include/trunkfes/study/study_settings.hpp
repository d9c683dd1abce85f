// A study's own settings, and their names resolved against a model: its cases' segment and
// muscle names become muscle indices, its [seated] settings the model's seated setup; case lists
// as a user writes them.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <trunkfes/optimization/recruitment.hpp>
#include <trunkfes/study/case.hpp>
#include <trunkfes/study/seated_statics.hpp>

namespace trunkfes {

// One axis of the posture grid (deg).
struct GridAxis {
  double from_deg = 0, to_deg = 0, step_deg = 1;
  // from, from + step, ... up to to (empty when to < from). InputError for a step that is not
  // positive, a non-finite bound, or more than 100000 values (the study file's limit).
  std::vector<double> values_deg() const;
};

// A case as the study names it: its channels as segment names.
struct CaseDefinition {
  int id = 0;
  std::string name;
  std::vector<std::vector<std::string>> channels;  // segment names tied per channel (each side its own channel)
};

// A study as its stages see it, whatever file it came from: its source and name (for messages
// and outputs), the subject and seated-posture settings, the grid, the sides, the segments and
// cases, the recruitment criterion and what the outputs show. The study file's reader
// (setup/study_file.hpp) fills it, and beside it each analysis' and stage's own section.
struct StudySettings {
  std::string file;  // the study file
  std::string name;
  std::string model_path;  // resolved against the study file's folder
  SubjectSettings subject;
  std::string hip_passive = "sci";
  SeatedSetupSettings seated;  // [seated]: how a posture maps to the model, and the equilibrium DOFs
  GridAxis pitch, roll;
  std::vector<std::string> sides = {"r", "l"};  // [study] sides: each segment is one channel per side
  // [study] criterion: "sum_of_squares" (the reference study's, the default), "sum_of_cubes" or "min_max"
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
  // The cases whose hand-force polytopes are mapped over the grid (analysis/hand_force.hpp), and
  // the postures (trunk pitch, roll; deg) their 3D polytopes are found at.
  std::vector<int> hand_force_cases;
  std::vector<std::pair<double, double>> hand_force_postures_deg = {{0.0, 0.0}};
};

// A channel's name in the cases and outputs: its segments joined by "+", then the side ("EO+IO_l").
std::string channel_name(const std::vector<std::string>& segments, const std::string& side);

// The case's channels as muscle indices of `model`: every segment name must
// be defined, every name or pattern must match a muscle, and no muscle may be
// in two channels of one case (InputError otherwise).
Case build_case(const Model& model, const StudySettings& study, const CaseDefinition& def);
// The case with this id; InputError naming the study file if none.
const CaseDefinition& find_case(const StudySettings& study, int id);
// The muscles of `model` a segment's entries match on one side, in model order.
std::vector<int> segment_muscles(const Model& model, const StudySettings& study, const std::string& segment,
                                 const std::string& side);
// The study's strength profile ([subject] strength) applied to a loaded model: each changed
// segment's muscles (both sides) get their Fmax scaled and tendon slack length moved. Segments
// the study does not define are left alone. The seed profile changes nothing.
void apply_strength_profile(Model& model, const StudySettings& study);
// The study's seated setup on `model`, errors prefixed with the study file.
SeatedSetup make_study_setup(const Model& model, const StudySettings& study);

// Channels per side of a case: its channels over the study's sides ([study] sides).
std::size_t channels_per_side(const Case& c, const StudySettings& study);
// What a case's channel set is, for labels: the first side's channels without the side suffix
// ("ES, EO+IO, G1+G2+G3, IL+PM"), or "18 channels per side" past six.
std::string channel_set_label(const Case& c, const StudySettings& study);

// Case ids written as "1,8,12-16": every id once and defined in the study, in the order given.
// Throws InputError saying what is wrong (not naming the list: the caller does).
std::vector<int> parse_case_list(const std::string& list, const StudySettings& study);

}  // namespace trunkfes
