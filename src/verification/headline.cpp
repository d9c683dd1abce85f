// The reference study's headline results against the study run on the model (the calibration's
// targets at the study's own settings).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <trunkfes/report/calibration_outputs.hpp>
#include <trunkfes/study/study.hpp>
#include <trunkfes/verification/verification.hpp>

namespace trunkfes {

namespace {
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
}  // namespace

void add_headline_checks(const Model& model, const StudyDefinition& study, VerificationFindings& rep, int threads) {
  const CalibrationSettings& def = study.calibration;
  if (!def.present) return;
  std::vector<int> cases;
  for (const CalibrationTarget& t : def.targets) cases.push_back(t.case_id);
  const bool ra_finding =
      std::any_of(study.cases.begin(), study.cases.end(), [](const CaseDefinition& c) { return c.id == 7; }) &&
      std::any_of(study.cases.begin(), study.cases.end(), [](const CaseDefinition& c) { return c.id == 8; });
  if (ra_finding) cases.insert(cases.end(), {7, 8});
  std::sort(cases.begin(), cases.end());
  cases.erase(std::unique(cases.begin(), cases.end()), cases.end());
  const StudyResult r = run_study_summaries(model, study, cases, threads);
  std::string settings;
  for (const CalibrationUnknown& u : def.unknowns)
    settings += (settings.empty() ? "" : ", ") + u.setting + " " + fixed(subject_setting(study, u.setting), 2);
  for (const CalibrationTarget& t : def.targets) {
    const double v = headline_value(find_case_result(r, t.case_id), t.quantity);
    const bool edge = at_grid_edge(study, t.quantity, v);
    VerificationCheck c("headline: " + calibration_target_label(t) + " (SCI, the study's grid; calibrated: " + settings + ")",
                        fixed(t.value, 1) + " (Lambrecht et al. 2009)", fixed(v, 1) + (edge ? " (the grid's edge)" : ""),
                        "within " + fixed(t.tolerance, 1) + " (trunkfes calibrate)", target_met(t, v));
    // The one headline result no calibrated value meets with the others: a finding, shown as a miss.
    if (!c.pass && t.case_id == 8 && t.quantity == CalibrationQuantity::Extension)
      c.accepted_miss =
          "(finding): the seated pelvic tilt that meets case 8's flexion and load (-1..5.5 deg) lets the hip flexors hold "
          "the trunk to the grid's edge in extension; 9 deg needs a tilt of 13.5-22.5 deg, which loses the flexion and "
          "load targets (calibration scan)";
    rep.checks.push_back(c);
  }
  if (ra_finding) {
    const CaseResult &c7 = find_case_result(r, 7), &c8 = find_case_result(r, 8);
    VerificationCheck c(
        "headline: RA tied to the obliques (case 7) against the obliques alone (case 8)",
        "case 7 holds fewer postures: flexed postures then need more ES co-contraction (Lambrecht et al. 2009)",
        "case 7 " + std::to_string(c7.feasible_count) + ", case 8 " + std::to_string(c8.feasible_count) + " postures",
        "case 7 fewer than case 8", c7.feasible_count < c8.feasible_count);
    if (!c.pass)
      c.accepted_miss =
          "(finding): in this model RA's forced activation adds lateral bend where the obliques run out (case 7 holds "
          "every posture case 8 holds, and more at the largest rolls); see docs/reproduction.md";
    rep.checks.push_back(c);
  }
}

}  // namespace trunkfes
