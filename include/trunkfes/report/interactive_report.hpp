// The study report a results folder opens with: index.html and its report/ folder,
// viewable from file:// with no network or server. index.html holds the case table (sortable;
// each row links its CSV, .sto files and figures), the glossary of segment abbreviations, the
// posture angles' signs and the static figures, so it reads without JavaScript too; with it, the
// page draws each case's maps with Plotly.js (hover a posture for pitch, roll, held, objective and
// maximum hand load; click it for the excitations, muscle forces, required and lumbar constraint
// moments), overlays a second case (its feasible boundary, the load difference), mirrors a
// one-sided roll grid onto both sides where check_mirror_symmetry found the study symmetric, and
// orders the cases per goal (feasible %, flexion, extension, lateral bend, load at nominal).
//
// report/ holds report.js, report.css, posture_signs.svg and the Plotly.js bundle with its licence
// (report_assets.hpp); study.js, the study's data (`trunkfesStudy({...})`: grid, DOFs, mirror,
// glossary, and per case its summary, files and side pairing); and case_NN.js per case,
// `trunkfesCaseTable(id, "<case_NN.csv>")`: the case table's own text, so the page shows the
// digits the CSV has.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/report/html.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

// Writes index.html and report/ into `dir`, which already holds the case tables (case_NN.csv),
// .sto files and figures of `res`; throws OutputError naming the file when a write fails.
// With `extras.selection` (the channel-set search, its folder written as dir/select), the page
// has a section on it (select_summary_html); without, and with a [select] in the study, it says
// how to run it. With `extras.criteria` (written as dir/criteria), a section on the recruitment
// criteria side by side (criteria_section_html).
struct StudyExtras {
  const SelectResult* selection = nullptr;
  const std::vector<CriterionRun>* criteria = nullptr;
  const HandForceStudy* hand_force = nullptr;
  const RobustnessResult* robustness = nullptr;  // written as dir/robustness
  bool select_section = false;                   // the study has a [select] section: without `selection`, how to run it
};
void write_interactive_report(const StudyResult& res, const Model& model, const MirrorSymmetry& mirror,
                              const std::filesystem::path& dir, const std::vector<int>& excitation_cases,
                              const StudyExtras& extras = {});

}  // namespace trunkfes
