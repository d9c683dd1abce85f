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

// Figures (PNG and SVG): the feasible-posture map of each case with case 1's
// boundary, the maximum-load map with a colour bar, excitation maps of every
// channel for `excitation_cases`, and a summary chart.
void write_study_figures(const StudyResult& result, const std::filesystem::path& dir, const std::vector<int>& excitation_cases);
// index.html: the summary table and every figure, viewable without a server.
void write_study_index(const StudyResult& result, const std::filesystem::path& dir, const std::vector<int>& excitation_cases);

// OpenSim Storage (.sto) text: header (name, version=1, nRows, nColumns,
// inDegrees, endheader), then tab-separated columns, the first named "time".
std::string storage_text(const std::string& name, const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, bool in_degrees);

}  // namespace trunkfes
