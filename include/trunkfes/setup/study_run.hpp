// Everything a study file asks for, planned once and run: the grid's cases, and beside them the
// channel search ([select]), the Monte Carlo ([robustness]), the other recruitment criteria and
// the hand-force polytopes ([outputs]). The command line's `study` and Python's run_study both
// run a study file through it.
#pragma once
#include <functional>
#include <optional>
#include <vector>

#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

// What a run is asked to do.
struct StudyRequest {
  std::vector<int> case_ids;          // the grid's cases (case 1 always runs); empty: every case
  std::vector<int> excitation_cases;  // compared under [outputs] compare_criteria; empty: the study's excitation-map cases
  bool select = false;                // also [select]'s search (InputError when the study has none)
  bool robustness = false;            // also [robustness]'s Monte Carlo (InputError when the study has none)
  bool outputs = true;                // also [outputs]' criteria comparison and hand-force polytopes
  bool keep_postures = false;         // every posture's solution kept in the result (one process; no sink)
  int threads = 0;                    // <= 0: OpenMP's default; results do not depend on it
};

// How several processes share the work (one process: the defaults); the outputs' extras
// (criteria, hand force) run on the writing process only.
struct StudyShares {
  BlockShare grid;
  PostureShare select;
  SampleShare robustness;
  bool writes = true;  // this process writes the results (MPI rank 0)
};

// The run's one plan: every case the run needs (every case of the study when the channel search
// or the Monte Carlo runs: the search places them all, the Monte Carlo has its own), and the
// grid's cases among them.
struct StudyRunPlan {
  StudyPlan all;
  StudyPlan grid;
};
// InputError naming the study file: an empty grid, no nominal posture, an unknown case, a
// requested [select] or [robustness] the study has not.
StudyRunPlan plan_study_run(const Model& model, const StudyDefinition& study, const StudyRequest& request);

struct StudyRun {
  StudyResult result;  // the grid's summaries (its postures went to the sink, or are kept)
  std::optional<SelectResult> selection;
  std::optional<std::vector<CriterionRun>> criteria;
  std::optional<HandForceStudy> hand_force;
  std::optional<RobustnessResult> robustness;
  // [outputs] hand_force cases this run left out (not among its cases): no polytopes for them.
  std::vector<int> hand_force_not_run;
  double grid_seconds = 0, extra_seconds = 0;  // wall time of the grid, and of everything beside it
};
// Runs the plan: the grid block by block into `sink` (run_study_streamed), then what the request
// adds. Deterministic whatever the thread and process counts.
StudyRun run_study_file(const Model& model, const StudyDefinition& study, const StudyRunPlan& plan, const StudyRequest& request,
                        const PostureBlockSink& sink, const std::function<void(long, long)>& progress = {},
                        const StudyShares& shares = {});

}  // namespace trunkfes
