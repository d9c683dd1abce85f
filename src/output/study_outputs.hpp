// The results folder of a study: summary.csv and summary.json (one row per
// case), case_NN.csv (every posture), case_NN_excitations.sto (OpenSim
// Storage), and study.toml (the study file, with the program version).
#pragma once
#include <filesystem>
#include <string>

#include "study/study.hpp"

namespace trunkfes {

void write_study_results(const StudyResult& result, const Model& model, const std::filesystem::path& dir,
                         const std::string& study_file_text);

// OpenSim Storage (.sto) text: header (name, version=1, nRows, nColumns,
// inDegrees, endheader), then tab-separated columns, the first named "time".
std::string storage_text(const std::string& name, const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, bool in_degrees);

}  // namespace trunkfes
