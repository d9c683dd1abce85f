// The study: every case over the posture grid (SPEC section 2, "Results per
// case"). Postures are independent, so they run in parallel (OpenMP) into
// fixed slots: the results are identical whatever the thread count.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "modelfile/storage_reader.hpp"
#include "study/study_file.hpp"

namespace trunkfes {

struct CaseResult {
  Case c;
  std::vector<PostureSolution> grid;  // index = pitch_index * n_roll + roll_index
  int feasible_count = 0;
  double feasible_percent_of_case1 = 0;  // feasible postures / case 1's feasible postures, %
  bool nominal_feasible = false;
  // Within the feasible region connected to the nominal posture (deg); NaN when the nominal posture is infeasible.
  double max_flexion_deg = 0, max_extension_deg = 0, max_lateral_bend_deg = 0;
  double load_at_nominal = 0, max_load = 0, max_load_pitch_deg = 0, max_load_roll_deg = 0;
};

struct StudyResult {
  StudyDefinition definition;
  std::vector<double> pitch_deg, roll_deg;
  std::vector<CaseResult> cases;
  int nominal_index = 0;  // grid index nearest to (0, 0)
  std::vector<std::string> coupled_levels;  // joint names, the rows of PostureSolution::constraint_moment
  std::vector<std::string> dof_names;       // the equilibrium DOFs, the rows of PostureSolution::required_moment
};

// Runs the listed cases (all when empty). `progress(done, total)` is called
// from one thread now and then; threads <= 0 uses OpenMP's default.
StudyResult run_study(const Model& model, const StudyDefinition& study, const std::vector<int>& case_ids, int threads,
                      const std::function<void(long, long)>& progress = {});

// A recorded trunk motion evaluated posture by posture (`trunkfes track`):
// the frames' trunk pitch and roll are read from the named columns (degrees
// when the file says inDegrees=yes, else radians) and each frame is solved
// for `case_id` as one grid posture would be. `motion_label` names the file
// in errors (a missing column lists those present).
// A recorded motion frame by frame. The motion gives trunk pitch and roll
// columns, or (when it has neither) model coordinates, from which the study's
// [seated] sums give each frame's posture; the frame is then solved in the
// study's posture (its pelvic-lumbar rhythm), and `recorded` keeps the split
// the motion itself had.
struct TrackedMotion {
  Case c;
  std::vector<double> time;  // the table's first column
  std::vector<PostureSolution> frames;
  bool from_coordinates = false;
  std::vector<TrunkPosture> recorded;  // per frame, when from_coordinates
};
TrackedMotion track_motion(const Model& model, const StudyDefinition& study, int case_id, const StorageTable& motion,
                           const std::string& motion_label, const std::string& pitch_column,
                           const std::string& roll_column, int threads);

}  // namespace trunkfes
