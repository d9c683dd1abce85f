#include <trunkfes/setup/study_run.hpp>

#include <algorithm>
#include <chrono>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The ids of the run's cases that `wanted` lists, in the run's order.
std::vector<int> run_cases_among(const StudyResult& r, const std::vector<int>& wanted) {
  std::vector<int> ids;
  for (const auto& c : r.cases)
    if (std::find(wanted.begin(), wanted.end(), c.c.id) != wanted.end()) ids.push_back(c.c.id);
  return ids;
}
}  // namespace

StudyRunPlan plan_study_run(const Model& model, const StudyDefinition& study, const StudyRequest& request) {
  if (request.select && !study.select.present) throw InputError(study.file + ": no [select] section: nothing to search");
  if (request.robustness && !study.robustness.present) throw InputError(study.file + ": no [robustness] section");
  // The search places every case, and the Monte Carlo runs its own: both plan from every case.
  const bool every_case = request.select || request.robustness;
  StudyRunPlan p;
  p.all = plan_study(model, study, every_case ? std::vector<int>{} : request.case_ids);
  p.grid = every_case ? plan_subset(p.all, request.case_ids) : p.all;
  return p;
}

StudyRun run_study_file(const Model& model, const StudyDefinition& study, const StudyRunPlan& plan, const StudyRequest& request,
                        const PostureBlockSink& sink, const std::function<void(long, long)>& progress,
                        const StudyShares& shares) {
  StudyRun run;
  const auto t0 = std::chrono::steady_clock::now();
  run.result = request.keep_postures ? run_study(model, plan.grid, request.threads, progress)
                                     : run_study_streamed(model, plan.grid, request.threads, sink, progress, 0, shares.grid);
  run.grid_seconds = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  if (request.select) run.selection = run_select(model, plan.all, study.select, study.robustness, request.threads, shares.select);
  // The excitation-map cases under the other criteria: small (the writing process only).
  const std::vector<int>& maps = request.excitation_cases.empty() ? study.excitation_map_cases : request.excitation_cases;
  if (request.outputs && !study.compare_criteria.empty() && shares.writes)
    run.criteria =
        run_criteria_comparison(model, plan.grid, study.compare_criteria, run_cases_among(run.result, maps), request.threads);
  // [robustness], every process its share of the samples.
  if (request.robustness)
    run.robustness = run_robustness(model, plan.all, study.robustness, robustness_cases(study, study.robustness, {}),
                                    request.threads, 0, shares.robustness);
  if (request.outputs && !study.hand_force_cases.empty() && shares.writes) {
    const std::vector<int> mapped = run_cases_among(run.result, study.hand_force_cases);
    for (int id : study.hand_force_cases)
      if (std::find(mapped.begin(), mapped.end(), id) == mapped.end()) run.hand_force_not_run.push_back(id);
    if (!mapped.empty()) run.hand_force = run_hand_force(model, plan.grid, mapped, request.threads);
  }
  run.extra_seconds = seconds_since(t1);
  return run;
}

}  // namespace trunkfes
