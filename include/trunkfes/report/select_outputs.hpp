// The results folder of `trunkfes select`: ranking.csv (every admissible channel set,
// best first, with every score), ranking.json (the settings, the candidates, the proof that the
// search is exhaustive, the top sets and where each of the study's cases ranks), with figures
// top_sets and pareto_front (PNG, SVG) and index.html, and study.toml.
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/analysis/select.hpp>

namespace trunkfes {

// Writes into `dir` (a ResultsFolder's staging folder); OutputError naming the file on failure.
void write_select_outputs(const SelectResult& result, const Model& model, const std::filesystem::path& dir,
                          const std::string& study_file_text);

// The search as HTML (the proof, the best sets, the Pareto front, where the study's cases rank,
// the two figures): the body of select's index.html and the study report's section on it.
// `figure_prefix` leads every link ("" in the select folder, "select/" from the study's);
// headings are <h`level`>.
std::string select_summary_html(const SelectResult& result, const std::string& figure_prefix, int level);

}  // namespace trunkfes
