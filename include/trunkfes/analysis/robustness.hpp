// How sure the answer is: the study's cases under uncertain parameters
// ([robustness] of the study file). Monte Carlo with a stated seed: sample s draws its parameters
// from its own random stream (SplitMix64 of seed and s), so the results do not depend on the thread
// count. Every parameter kind leaves the postures' kinematics and muscle paths as they are, so each
// posture is evaluated once and each sample rebuilds only its moments:
//   channel moments  sum over the channel's muscles of strength x moment-arm scale x r x F_active
//   required moments b - sum over bodies of (mass scale - 1) x gravity moment + scale x shift x
//                    (its change per metre of centre-of-mass shift), gravity being affine in both
//   hand load        the load moment at nominal, affine in the hand points' shift
// and solves the case's QP (the reference study's static optimization) at every posture, and the maximum-load LP at
// nominal. Where each channel's muscles share their strength and moment-arm draws, those enter as
// scales of the channel's moment column, so the set of postures held only grows with them: then,
// with nothing else varying, every strength and moment-arm scale at its lower bound is the exact
// worst case over their intervals. Muscles of one channel drawn apart turn its column as well as
// scale it, and the lower bounds are then only one corner (reported, not called a bound).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <trunkfes/study/study.hpp>

namespace trunkfes {

// [robustness]: the uncertain parameters of `trunkfes robustness`.
enum class UncertainKind {
  Strength,          // stimulated maximum force / Fmax of the muscles (replaces subject.stimulated_force_factor)
  MomentArm,         // a scale on the muscles' moment arms
  Mass,              // a scale on the bodies' masses
  MassCenterHeight,  // a shift (m) of the bodies' centres of mass along their own y axis
  HandLoadPosition,  // a shift (m) of the hand load points along an axis of their bodies
};
inline constexpr const char* kUncertainKindNames[5] = {"strength", "moment_arm", "mass", "mass_center_height",
                                                       "hand_load_position"};
enum class Distribution { Uniform, Normal };
// Which muscles or bodies share one draw: each its own, each segment its own (both sides), each
// channel of the case its own, or one for all.
enum class DrawPer { Each, Segment, Channel, All };
struct UncertainParameter {
  std::string name;  // as reported (default: the kind)
  UncertainKind kind = UncertainKind::Strength;
  std::vector<std::string> segments;  // strength, moment_arm: empty = every segment of the study
  std::vector<std::string> bodies;    // mass, mass_center_height: empty = every body but ground
  double low = 0, high = 0;           // the interval (a normal distribution is truncated to it)
  Distribution distribution = Distribution::Uniform;
  double mean = 0, sd = 0;  // normal: default the interval's middle and a quarter of its width
  DrawPer per = DrawPer::All;
  int axis = 0;  // hand_load_position: 0 x, 1 y, 2 z of the hand point's body
};
struct RobustnessSettings {
  bool present = false;
  long samples = 1000;
  std::uint64_t seed = 1;
  std::vector<int> cases;    // empty: the excitation-map cases
  double probability = 0.9;  // "robust": held in at least this share of the samples
  std::vector<UncertainParameter> parameters;
};

// What one run of a case gives (a sample, the nominal model, the worst case, a tornado end).
struct RobustnessSummary {
  int feasible_count = 0;
  double feasible_percent_of_grid = 0;                                          // of the grid's postures
  double max_flexion_deg = 0, max_extension_deg = 0, max_lateral_bend_deg = 0;  // NaN when nominal is not held
  double load_at_nominal = 0;                                                   // N (0 when not held)
};
inline constexpr const char* kRobustnessSummaryNames[5] = {"feasible_percent_of_grid", "max_flexion_deg", "max_extension_deg",
                                                           "max_lateral_bend_deg", "load_at_nominal_N"};
double summary_value(const RobustnessSummary& s, int which);  // which: index into kRobustnessSummaryNames

// The 5th, 50th and 95th percentiles of a result over the samples (NaN samples left out; NaN when
// all are). Linear interpolation between order statistics (Hyndman & Fan type 7, R's default).
struct Band {
  double p5 = 0, median = 0, p95 = 0;
  int defined = 0;  // samples where the result is defined
};
Band percentile_band(std::vector<double> values);

struct RobustnessCase {
  Case c;
  RobustnessSummary nominal, worst_case;  // worst_case: every strength and moment-arm scale at its lower bound
  bool worst_case_exact = false;          // that corner is the exact worst case (see above)
  std::string worst_case_inexact_reason;  // why it is not ("" when it is): the parameter and channel
  std::vector<RobustnessSummary> samples;
  std::vector<int> held_count;                 // per grid posture: samples holding it
  std::vector<char> nominal_held, worst_held;  // per grid posture
  Band bands[5];                               // per kRobustnessSummaryNames
  int robust_count = 0;                        // postures held in >= probability of the samples
  // Tornado: per parameter, the case at its low and high end (the others nominal).
  std::vector<RobustnessSummary> low, high;
  // Per sample, the draws in order (each parameter's groups: muscles, segments, the case's
  // channels or bodies drawn apart), and their labels.
  std::vector<std::string> draw_labels;
  std::vector<std::vector<double>> draws;
};

struct RobustnessResult {
  StudySettings study;  // the study it was run on
  RobustnessSettings settings;
  std::vector<double> pitch_deg, roll_deg;
  long nominal_index = 0;
  long samples = 0;
  std::uint64_t seed = 0;
  double probability = 0.9;
  std::vector<std::string> parameter_names;
  std::vector<RobustnessCase> cases;
};

// What one evaluation of a posture leaves for the samples: per muscle its moment arm about each
// equilibrium DOF (dofs x muscles, m) and active force at full activation (Fmax f_L, N), the
// model's required active moments (N m) and, with `gravity`, per body its weight's moment about
// each DOF and that moment's change per metre of its centre's shift along its y axis (dofs x bodies).
struct PostureBasis {
  Eigen::MatrixXd moment_arm;
  std::vector<double> max_active;
  Eigen::VectorXd required;
  Eigen::MatrixXd gravity, com_slope;
};
// Of the posture evaluated into ws and `evaluated` (evaluate_seated_posture).
void posture_basis(const Model& model, const SeatedSetup& setup, const SeatedWorkspace& ws, const PostureSolution& evaluated,
                   bool gravity, PostureBasis& basis);

// [robustness]'s first `samples` samples, one posture at a time, for a search that evaluates its
// postures itself (select's robust score): sample k is `trunkfes robustness`'s sample k. Without
// a case, a parameter drawn per channel is refused (InputError naming it).
class PostureSampler {
 public:
  PostureSampler(const Model& model, const StudyPlan& plan, const RobustnessSettings& settings, long samples);
  long samples() const { return samples_; }
  bool moves_gravity() const { return moves_gravity_; }  // posture_basis needs `gravity`
  // Sample k at the posture of basis B: every muscle's capacity into ws.capacity, the required
  // moments into `required`.
  void apply(long k, const PostureBasis& B, SeatedWorkspace& ws, Eigen::VectorXd& required) const;

 private:
  struct Variations;
  std::shared_ptr<const Variations> variations_;
  const Model* model_ = nullptr;
  std::vector<int> all_muscles_;
  long samples_ = 0;
  bool moves_gravity_ = false;
};

// Which samples this process solves (those with index % count == this index) and how the
// processes' results are summed (every process gets the sum: an MPI_Allreduce). One process
// (count 1, no sum) solves every sample.
struct SampleShare {
  int index = 0, count = 1;
  std::function<void(std::vector<double>& values)> sum;
};

// The cases a run samples: `case_ids` when given, else the settings' cases, else the study's
// excitation-map cases.
std::vector<int> robustness_cases(const StudySettings& study, const RobustnessSettings& settings,
                                  const std::vector<int>& case_ids);

// A run's size before it starts (nothing solved): what it holds at its peak beyond the model (each
// case's draws and summaries per sample, the postures' bases) and writes (each case's
// samples.csv, maps and figures), in bytes. InputError as run_robustness gives it for what the
// model lacks.
struct RobustnessSize {
  long cases = 0, samples = 0, postures = 0, draws_per_sample = 0;  // draws: the most of any case
  double memory_bytes = 0, disk_bytes = 0;
};
RobustnessSize robustness_size(const Model& model, const StudyPlan& plan, const RobustnessSettings& settings,
                               const std::vector<int>& case_ids, long samples = 0);

// Runs `settings` on those cases of the plan (samples: the settings' unless > 0 here).
// InputError naming the study file and key for what the model lacks (a body, a muscle in two
// parameters of one kind), a case the plan has not, or a grid outside the model. Results do not
// depend on `threads` (<= 0: OpenMP's default).
// `progress(done, total)` is called with the samples run (every case's), from one thread at a time.
RobustnessResult run_robustness(const Model& model, const StudyPlan& plan, const RobustnessSettings& settings,
                                const std::vector<int>& case_ids, int threads, long samples = 0, const SampleShare& share = {},
                                const std::function<void(long, long)>& progress = {});

}  // namespace trunkfes
