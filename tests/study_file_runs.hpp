// The analyses run on a whole study file, planned as each command plans them: what most tests
// ask for (a study read or built in the test), in one line.
#pragma once
#include <vector>

#include <trunkfes/analysis/calibration.hpp>
#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/controller/controller.hpp>
#include <trunkfes/setup/study_file.hpp>

namespace trunkfes {

// `trunkfes select`'s plan: every case of the study (the search places them all).
inline SelectResult run_select(const Model& model, const StudyDefinition& study, int threads, const PostureShare& share = {}) {
  return run_select(model, plan_study(model, study, {}), study.select, study.robustness, threads, share);
}
inline RobustnessResult run_robustness(const Model& model, const StudyDefinition& study, const std::vector<int>& case_ids,
                                       int threads, long samples = 0, const SampleShare& share = {}) {
  const StudyPlan plan = plan_study(model, study, robustness_cases(study, study.robustness, case_ids));
  return run_robustness(model, plan, study.robustness, case_ids, threads, samples, share);
}
inline HandForceStudy run_hand_force(const Model& model, const StudyDefinition& study, const std::vector<int>& case_ids,
                                     int threads) {
  return run_hand_force(model, plan_study(model, study, case_ids), case_ids, threads);
}
inline ControllerExport export_controller(const Model& model, const StudyDefinition& study, int case_id, int threads) {
  return export_controller(model, plan_study(model, study, {case_id}), study.controller, case_id, threads);
}
inline CalibrationResult calibrate(const Model& model, const StudyDefinition& study, int threads) {
  return calibrate(model, study, study.calibration, threads);
}
inline PostureSampler sampler_of(const Model& model, const StudyDefinition& study, long samples) {
  return PostureSampler(model, plan_study(model, study, {1}), study.robustness, samples);
}

}  // namespace trunkfes
