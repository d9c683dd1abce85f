// The results folder of a study: summary.csv and summary.json (one row per
// case), case_NN.csv (every posture), case_NN_excitations.sto and
// case_NN_forces.sto (OpenSim Storage, the feasible postures), case_NN_controls.sto
// (OpenSim controls: every muscle's excitation along the zero-roll pitch sweep of the
// feasible postures connected to nominal, 1 deg/s; absent if nominal is not held), study.toml (the
// study file, with the program version) and, with figures, the feasible-posture
// map of each case with case 1's boundary, the maximum-load map with a colour
// bar, excitation maps of every channel of the excitation cases, a summary
// chart (PNG and SVG) and the interactive report, index.html with report/ (interactive_report.hpp).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <trunkfes/analysis/select.hpp>
#include <trunkfes/report/interactive_report.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

// Writes a study's results folder while the study runs (run_study_streamed's sink): each block
// of postures is appended to the case tables and to a scratch file of what the figures need, so
// memory does not grow with the grid or the number of cases. Everything goes into `dir` (a
// ResultsFolder's staging folder); throws OutputError naming the file when a write fails.
class StudyWriter {
 public:
  // `plan`: the study about to run (its grid, cases and seated setup); `mirror`: whether its
  // answers are mirror-symmetric (check_mirror_symmetry), with which the report mirrors a
  // one-sided grid's maps (not symmetric: drawn as solved).
  StudyWriter(const StudyPlan& plan, const Model& model, std::filesystem::path dir, std::vector<int> excitation_cases,
              MirrorSymmetry mirror = {});
  ~StudyWriter();
  StudyWriter(const StudyWriter&) = delete;
  StudyWriter& operator=(const StudyWriter&) = delete;
  void append(long first, const std::vector<std::vector<PostureSolution>>& block);
  // The summaries, study.toml and the .sto files; then, when the study asks for figures
  // (result.study.figures, [outputs] figures), every figure and index.html. With
  // `extras.selection` (the study's channel-set search), its folder as select/
  // (write_select_outputs), with `extras.criteria` (run_criteria_comparison) criteria/
  // (write_criteria_outputs), and a section of index.html on each.
  void finish(const StudyResult& result, const std::string& study_file_text, const StudyExtras& extras = {});

 private:
  struct CaseFiles;
  const Model& model_;
  std::filesystem::path dir_;
  std::vector<int> excitation_cases_;
  StudyResult header_;  // the grid, cases and names (no postures)
  MirrorSymmetry mirror_;
  std::vector<std::unique_ptr<CaseFiles>> cases_;
};

// An OpenSim controls file (what the forward tools read as excitations): columns "time" and every
// model muscle, rows of a time (s) and muscle_excitations' values, inDegrees=no.
std::string controls_storage_text(const std::string& name, const Model& model, const std::vector<std::vector<double>>& rows);

// What writing a study's results folder takes beyond the run itself (bytes): on disk, and in
// memory while the figures are drawn.
struct StudyOutputEstimate {
  double disk_bytes = 0, memory_bytes = 0;
};
StudyOutputEstimate estimate_study_outputs(const StudyResult& header, const std::vector<int>& excitation_cases);

// Bytes the results folder takes per posture of a case (its table row, and its .sto rows when
// the posture is feasible), estimated from the column counts: for the estimate before a run.
double estimated_bytes_per_posture(const StudyResult& header, std::size_t case_index);

}  // namespace trunkfes
