// The results folder of `trunkfes robustness`:
//   summary.json              settings, parameters, and per case the nominal, worst-case, median
//                             and 5-95 % band of each headline result, the postures held robustly,
//                             the tornado (each parameter at its low and high end)
//   case_NN_probability.csv   per grid posture: the share of samples holding it, nominal, worst case
//   case_NN_samples.csv       per sample: the headline results and every draw
//   study.toml                the study file run
//   and, with figures, per case: case_NN_probability (map), case_NN_distribution (feasible % and
//   load at nominal over the samples), case_NN_tornado; index.html shows them.
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/model/model.hpp>

namespace trunkfes {

// The page's body (tables and figures; links and images prefixed with `prefix`, headings from
// level `level` + 1): robustness's own index.html, and a section of a study's report.
std::string robustness_summary_html(const RobustnessResult& r, const std::string& prefix, int level);

void write_robustness_outputs(const RobustnessResult& r, const std::filesystem::path& dir, const std::string& study_text);

}  // namespace trunkfes
