// A study resolved against a model: its cases' segment and muscle names become muscle indices,
// its [seated] settings the model's seated setup; case lists as a user writes them.
#pragma once
#include <string>
#include <vector>

#include <trunkfes/study/case.hpp>
#include <trunkfes/study/study_file.hpp>

namespace trunkfes {

// The case's channels as muscle indices of `model`: every segment name must
// be defined, every name or pattern must match a muscle, and no muscle may be
// in two channels of one case (InputError otherwise).
Case build_case(const Model& model, const StudyDefinition& study, const CaseDefinition& def);
// The case with this id; InputError naming the study file if none.
const CaseDefinition& find_case(const StudyDefinition& study, int id);
// The muscles of `model` a segment's entries match on one side, in model order.
std::vector<int> segment_muscles(const Model& model, const StudyDefinition& study, const std::string& segment,
                                 const std::string& side);
// The study's strength profile ([subject] strength) applied to a loaded model: each changed
// segment's muscles (both sides) get their Fmax scaled and tendon slack length moved. Segments
// the study does not define are left alone. The seed profile changes nothing.
void apply_strength_profile(Model& model, const StudyDefinition& study);
// The study's seated setup on `model`, errors prefixed with the study file.
SeatedSetup make_study_setup(const Model& model, const StudyDefinition& study);

// Channels per side of a case: its channels over the study's sides ([study] sides).
std::size_t channels_per_side(const Case& c, const StudyDefinition& study);
// What a case's channel set is, for labels: the first side's channels without the side suffix
// ("ES, EO+IO, G1+G2+G3, IL+PM"), or "18 channels per side" past six.
std::string channel_set_label(const Case& c, const StudyDefinition& study);

// Case ids written as "1,8,12-16": every id once and defined in the study, in the order given.
// Throws InputError saying what is wrong (not naming the list: the caller does).
std::vector<int> parse_case_list(const std::string& list, const StudyDefinition& study);

}  // namespace trunkfes
