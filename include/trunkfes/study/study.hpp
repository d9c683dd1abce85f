// The study: every case over the posture grid, each posture's static optimization and its
// summaries per case (Lambrecht et al. 2009's results per case). Postures are independent, so they run in parallel (OpenMP) into
// fixed slots: the results are identical whatever the thread count.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <trunkfes/model/units.hpp>
#include <trunkfes/study/study_settings.hpp>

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
  StudySettings study;  // what was run: names, sides, segments, outputs
  std::vector<double> pitch_deg, roll_deg;
  std::vector<CaseResult> cases;
  long nominal_index = 0;                   // grid index of (0, 0)
  std::vector<std::string> coupled_levels;  // joint names, the rows of PostureSolution::constraint_moment
  std::vector<std::string> dof_names;       // the equilibrium DOFs, the rows of PostureSolution::required_moment
};

// How far the feasible region 4-connected to the nominal posture reaches (deg): the largest pitch
// (flexion), -pitch (extension) and |roll| in it; NaN when the nominal posture is not feasible.
// `feasible` per grid index (pitch_index * n_roll + roll_index).
struct RegionExtent {
  bool nominal_feasible = false;
  double max_flexion_deg = 0, max_extension_deg = 0, max_lateral_bend_deg = 0;
};
RegionExtent feasible_region_extent(const std::vector<double>& pitch_deg, const std::vector<double>& roll_deg, long nominal_index,
                                    const std::vector<bool>& feasible);
// The feasible postures 4-connected to the nominal one, per grid index (none when the nominal
// posture is not feasible): the region the extent above is measured in.
std::vector<bool> connected_feasible_region(std::size_t pitches, std::size_t rolls, long nominal_index,
                                            const std::vector<bool>& feasible);

// A study ready to run: the grid, the cases (no postures solved yet), the seated setup. Throws
// InputError, naming the study file, for an empty grid, a grid without (0, 0) and
// unknown case ids (a grid leaving the model's coordinate ranges: run_study_streamed, before any
// solve).
struct StudyPlan {
  StudyResult header;  // grids empty, summaries zero
  SeatedSetup setup;
};
StudyPlan plan_study(const Model& model, const StudySettings& study, const std::vector<int>& case_ids);
// The plan of some of a plan's cases, as plan_study would give them (ids in the order given, case 1
// first when not listed; empty: every case), without resolving anything again. InputError naming
// the study file for an id the plan has not.
StudyPlan plan_subset(const StudyPlan& plan, const std::vector<int>& case_ids);

// Throws InputError naming the study file and the first grid posture that maps outside the
// model's coordinate ranges (what run_study_streamed checks before any solve).
void check_grid_inside_model(const Model& model, const StudyPlan& plan);

// Receives the solved postures block by block, in grid order, from one thread: block[c][i] is the
// c-th case's solution at grid index first + i. It may move the solutions out (the block's storage
// is refilled for the next one).
using PostureBlockSink = std::function<void(long first, std::vector<std::vector<PostureSolution>>& block)>;

// Postures per block when none is given: about 8192 solutions held at once, whatever the cases.
long default_block_postures(std::size_t cases);

// Which postures of each block this process solves (those with grid index % count == index), and
// how the block's solutions reach process 0, which writes (beyond one machine):
// `gather` gets this process's solutions packed as doubles and must return, on process 0, every
// process's pack in rank order (as MPI_Gatherv gives them), elsewhere nothing. One process
// (count 1, no gather) solves every posture.
struct BlockShare {
  int index = 0, count = 1;
  std::function<std::vector<std::vector<double>>(const std::vector<double>& mine)> gather;
};

// Runs a plan block by block and hands each block to `sink`; first checks that every grid
// posture maps inside the model's coordinate ranges (InputError naming the study file,
// the posture and the coordinate). Memory is one block of solutions
// plus 1 bit per posture and case (the summaries'), however large the grid. The returned result
// has every summary and empty grids. Results do not depend on the block size, thread count or
// process count; with a BlockShare of several processes, the sink's blocks and the summaries are
// whole on process 0 only (the others see their own postures).
StudyResult run_study_streamed(const Model& model, const StudyPlan& plan, int threads, const PostureBlockSink& sink,
                               const std::function<void(long, long)>& progress = {}, long block_postures = 0,
                               const BlockShare& share = {});

// Seconds one posture takes on one thread, every case of the plan solved (evaluation, QPs, load
// LPs), measured on up to `samples` postures spread over the grid: for the estimate before a run.
double measure_seconds_per_posture(const Model& model, const StudyPlan& plan, int samples = 8);

// The two parts of a posture's cost, timed on up to `samples` postures spread over the grid: its
// evaluation (geometry, gravity, passive moments) and one QP of a planned case (the mean over the
// plan's cases), seconds; for the estimates of the searches and samplings that reuse one
// evaluation for many QPs.
struct PostureTiming {
  double evaluate_seconds = 0, qp_seconds = 0;
};
PostureTiming measure_posture_timing(const Model& model, const StudyPlan& plan, int samples = 5);

// Peak memory of run_study_streamed beyond the model (bytes): one block of solutions and the
// summaries' bits.
double estimated_streaming_bytes(const Model& model, const StudyPlan& plan, long block_postures = 0);

// Cases solved under each recruitment criterion, to set side by side: the study's own
// criterion first, then each of [outputs] compare_criteria (the study's own skipped). Each result
// keeps its grids (run_study); feasibility is the same in all (recruitment.hpp).
struct CriterionRun {
  RecruitmentCriterion criterion = RecruitmentCriterion::SumOfSquares;
  StudyResult result;
};
std::vector<CriterionRun> run_criteria_comparison(const Model& model, const StudyPlan& plan,
                                                  const std::vector<RecruitmentCriterion>& compare_criteria,
                                                  const std::vector<int>& case_ids, int threads);

// Runs the listed cases (all when empty), keeping every posture's solution in CaseResult::grid.
// `progress(done, total)` is called after each block; threads <= 0 uses OpenMP's default.
StudyResult run_study(const Model& model, const StudyPlan& plan, int threads,
                      const std::function<void(long, long)>& progress = {});
// The same, planned from the study's settings first.
StudyResult run_study(const Model& model, const StudySettings& study, const std::vector<int>& case_ids, int threads,
                      const std::function<void(long, long)>& progress = {});

// The same with no posture kept: every case's summary only (the memory of one block), for a
// caller that wants the headline results, as the calibration and verify do.
StudyResult run_study_summaries(const Model& model, const StudyPlan& plan, int threads);
StudyResult run_study_summaries(const Model& model, const StudySettings& study, const std::vector<int>& case_ids, int threads);
// The case of a study result with this id; InputError when the run has none.
const CaseResult& find_case_result(const StudyResult& result, int id);

// Whether the study's answer at trunk roll -r is its answer at +r with the sides swapped (the
// reference study solves one side only, the model being symmetric), checked rather than assumed: every
// case is solved at mirrored sample postures (the grid's pitch ends, nominal and quartiles, at its
// largest and middle |roll|) and feasibility, objective, maximum load, excitations, forces,
// required and lumbar constraint moments compared (1e-6 relative, at least 1e-6 absolute). The
// report mirrors a one-sided grid's maps with it. Needs two sides; a mirrored posture outside the
// model's coordinate ranges makes it not symmetric.
struct MirrorSymmetry {
  bool symmetric = false;
  std::string reason;                            // why not, naming the case, posture and quantity; empty when symmetric
  std::vector<int> dof_sign;                     // per equilibrium DOF: +1 or -1, how its moment changes when mirrored
  std::vector<int> constraint_axis_sign;         // per constraint moment axis (flexion, lateral bend, twist): +1 or -1
  std::vector<std::vector<int>> channel_mirror;  // per case, per channel: the other side's channel
  // Per case, per position in its muscle list (the channels' muscles in channel order, as the case
  // table's force columns): the mirrored muscle's position.
  std::vector<std::vector<int>> muscle_mirror;
};
MirrorSymmetry check_mirror_symmetry(const Model& model, const StudyPlan& plan);

// A recorded motion as numbers, whatever it was read from (an OpenSim Storage file, an array).
struct RecordedMotion {
  std::string label;                      // names the source in errors (its file name)
  std::vector<std::string> columns;       // labels; the first is time (s)
  std::vector<std::vector<double>> rows;  // one per frame, each of columns.size() values
  std::optional<AngleUnit> angles;        // unit of its angles; empty when the source does not say (refused)
};

// The seated postures of a motion's frames (`trunkfes track`). The motion gives trunk pitch and
// roll columns (`pitch_column`, `roll_column`), or, when it has neither, model coordinates (e.g. an
// inverse-kinematics result), from which the study's [seated] sums give each frame's posture.
// Throws InputError naming motion.label, the frame and the column: an unknown unit, an
// angle beyond 2 pi in radians (degrees mislabelled), no usable column (those present are listed),
// a frame outside the model's coordinate ranges.
struct MotionFrames {
  std::vector<double> time;            // s, per frame
  std::vector<double> pitch, roll;     // trunk pitch and roll (rad), per frame
  bool from_coordinates = false;       // read from model coordinates
  std::vector<TrunkPosture> recorded;  // per frame when from_coordinates: the motion's own split
};
MotionFrames motion_frames(const Model& model, const StudyPlan& plan, const RecordedMotion& motion,
                           const std::string& pitch_column, const std::string& roll_column);

// A motion solved frame by frame for `case_id` (a case of the plan), each frame as one grid posture would be, in the
// study's posture (its pelvic-lumbar rhythm). Results do not depend on `threads` (<= 0: OpenMP's
// default).
struct TrackedMotion {
  Case c;
  std::vector<double> time;  // s, per frame
  std::vector<PostureSolution> frames;
  bool from_coordinates = false;
  std::vector<TrunkPosture> recorded;  // per frame, when from_coordinates
  // When from_coordinates: the largest difference (rad) over the frames between the recorded pelvic
  // pitch and the one the study's pelvic-lumbar rhythm gives the frame's trunk pitch (the frames
  // are solved with the rhythm's): how far the motion's own split departs from it. 0 otherwise.
  double worst_pelvic_pitch_difference = 0;
};
// An OpenSim controls row: each model muscle's excitation, its channel's (0 for the
// muscles outside the case), for a solution `s` of case `c` (dim: the model's muscles).
std::vector<double> muscle_excitations(const Case& c, const PostureSolution& s, std::size_t muscles);

TrackedMotion track_motion(const Model& model, const StudyPlan& plan, int case_id, const MotionFrames& frames, int threads);

}  // namespace trunkfes
