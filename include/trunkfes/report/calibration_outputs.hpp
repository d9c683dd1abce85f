// The results folder of `trunkfes calibrate`:
//   scan.csv          per scanned value of the unknowns: every target's result, its residual in
//                     tolerances, the score, whether every target is met, the target cases' feasible %
//   calibration.json  the targets, the chosen values with their residuals, what each target admits
//                     along each unknown, and the sensitivity of every target to every setting
//   study.toml        the study file run
//   calibration_scan  (figure, with figures) every target's residual / tolerance along the first
//                     unknown, the band of +-1 where a target is met
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/analysis/calibration.hpp>
#include <trunkfes/setup/study_file.hpp>

namespace trunkfes {

// A target as people read it: "case 8 flexion_deg".
std::string calibration_target_label(const CalibrationTarget& t);

void write_calibration_outputs(const StudyDefinition& study, const CalibrationResult& r, const std::filesystem::path& dir,
                               const std::string& study_text, bool figures);

}  // namespace trunkfes
