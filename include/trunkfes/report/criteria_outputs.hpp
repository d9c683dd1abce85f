// The recruitment criteria side by side ([outputs] compare_criteria): criteria/ in a
// study's results folder holds criteria.csv (per case and criterion, every criterion's measure of
// that criterion's excitations, and how far they are from the study criterion's) and, with
// figures, per case and channel a figure of its excitation map under each criterion
// (criteria/case_NN_<channel>.png, .svg) and one of the differences from the study criterion's
// (criteria/case_NN_<channel>_difference.png, .svg).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <trunkfes/study/study.hpp>

namespace trunkfes {

// What one criterion's excitations of one case come to over the postures it holds.
struct CriterionSummary {
  int held = 0;                                     // postures held (the same under every criterion)
  double mean_sum_squares = 0, mean_sum_cubes = 0;  // of sum (F/Fmax)^2 and sum (F/Fmax)^3
  double mean_max_excitation = 0, max_max_excitation = 0;
  double mean_difference = 0, max_difference = 0;  // |u - u of the study's criterion|, over channels and postures
};
// `runs` as run_criteria_comparison gives them; case index c of each run's cases.
CriterionSummary summarise_criterion(const std::vector<CriterionRun>& runs, std::size_t run, std::size_t c, const Model& model);

// Writes dir/criteria/ (OutputError naming the file on failure).
void write_criteria_outputs(const std::vector<CriterionRun>& runs, const Model& model, const std::filesystem::path& dir);

// The report's section on them (links and images relative to the results folder).
std::string criteria_section_html(const std::vector<CriterionRun>& runs, const Model& model);

}  // namespace trunkfes
