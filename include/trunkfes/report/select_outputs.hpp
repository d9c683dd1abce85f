// The results folder of `trunkfes select` (issue 14): ranking.csv (every admissible channel set,
// best first, with every score), ranking.json (the settings, the candidates, the proof that the
// search is exhaustive, the top sets and where each of the study's cases ranks) and study.toml.
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/study/select.hpp>

namespace trunkfes {

// Writes into `dir` (a ResultsFolder's staging folder); OutputError naming the file on failure.
void write_select_outputs(const SelectResult& result, const Model& model, const std::filesystem::path& dir,
                          const std::string& study_file_text);

}  // namespace trunkfes
