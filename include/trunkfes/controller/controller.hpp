// A case's excitation maps as a posture controller (the designer's second question): the lookup table a
// stimulator's firmware runs, each channel's recruitment curve (excitation -> pulse width), and
// how far the table's interpolation between grid nodes departs from the exact solve. The table is
// read by the C99 runtime in runtime/trunkfes_controller.h, and so is it here: what is checked is
// the code the firmware runs.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <trunkfes_controller.h>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

// [controller]: how a channel's excitation becomes a
// stimulus, its recruitment curve (activation against pulse width; the runtime's
// trunkfes_recruitment_curve, runtime/trunkfes_controller.h).
enum class RecruitmentShape { Linear, Smooth };
inline constexpr const char* kRecruitmentShapeNames[2] = {"linear", "smooth"};
struct RecruitmentCurve {
  RecruitmentShape shape = RecruitmentShape::Linear;
  double threshold_us = 20.0, saturation_us = 200.0;  // 0 <= threshold < saturation
};
struct ControllerSettings {
  RecruitmentCurve recruitment;  // every channel's, unless listed below
  // [[controller.channel]]: a channel by its name in the cases ("ES_r", "EO+IO_l") and its curve.
  std::vector<std::pair<std::string, RecruitmentCurve>> channels;
  // The curve of the channel named so: its own or the default.
  const RecruitmentCurve& curve_of(const std::string& channel) const;
};

// One case's table over the study grid; nodes by grid index (pitch index * rolls + roll index).
struct ControllerTable {
  Case c;
  std::vector<double> pitch_deg, roll_deg;  // the grid's nodes (deg)
  long nominal_index = 0;
  std::vector<unsigned char> feasible;  // per node: the case holds it
  // Per node: in the controller's region, the feasible postures 4-connected to the nominal one
  // (the region the reference study's reach is measured in: the user moves within it, holding every posture on
  // the way).
  std::vector<unsigned char> region;
  std::vector<double> excitation;             // per node, one per channel: the study's excitation in the region, else 0
  std::vector<RecruitmentCurve> recruitment;  // per channel ([controller])
  // Roll < 0 is the mirror of roll > 0 (a one-sided grid from roll 0, and check_mirror_symmetry
  // found the model symmetric): channel_mirror gives each channel's other side.
  bool mirror_roll = false;
  std::string mirror_reason;  // why not, when not
  std::vector<int> channel_mirror;
  std::size_t channels() const { return c.channels.size(); }
};

// The table of `case_index` in a study run that kept its grids (run_study).
ControllerTable make_controller_table(const StudyResult& study, std::size_t case_index, const MirrorSymmetry& mirror,
                                      const ControllerSettings& controller);

// The runtime's view of a table: pointers into `table`'s arrays and its own (channel names,
// curves). Valid while `table` lives; not copyable (it points into itself).
class RuntimeTable {
 public:
  explicit RuntimeTable(const ControllerTable& table);
  RuntimeTable(const RuntimeTable&) = delete;
  RuntimeTable& operator=(const RuntimeTable&) = delete;
  const trunkfes_controller_table& get() const { return table_; }

 private:
  trunkfes_controller_table table_{};
  std::vector<const char*> names_;
  std::vector<trunkfes_recruitment_curve> curves_;
};

// The runtime's curve for a study file's.
trunkfes_recruitment_curve runtime_curve(const RecruitmentCurve& curve);

// The table against the exact solve at every grid cell's centre whose four corners are in the
// region (where the runtime interpolates). Cells by index pitch cell * (rolls - 1) + roll cell.
struct InterpolationError {
  std::vector<double> pitch_deg, roll_deg;    // the cells' centres (deg)
  std::vector<unsigned char> checked;         // per cell: every corner in the region
  std::vector<unsigned char> exact_feasible;  // per cell: the exact solve holds its centre
  // Per cell and channel (channels per cell): |table - exact| excitation; NaN where unchecked or
  // the exact solve holds nothing.
  std::vector<double> error;
  std::vector<double> max_error;                 // per cell: the largest over the channels (NaN as above)
  std::vector<double> moment_residual;           // per cell: max over the DOFs of |A u_table - b| (N m), NaN unchecked
  std::vector<double> channel_max, channel_rms;  // per channel, over the cells checked and held exactly
  double max = 0, rms = 0;                       // over every channel and those cells
  double max_moment_residual = 0;                // N m, over the checked cells
  long cells_checked = 0, cells_exact_infeasible = 0;
};
InterpolationError interpolation_error(const Model& model, const StudyPlan& plan, const ControllerTable& table, int threads);

// `trunkfes export-controller`: case `case_id` of the plan solved over its grid, its table (each
// channel's curve from `settings`), and the interpolation error. InputError naming the study file
// for a case not in the plan, a grid of one pitch or one roll, and a case that does not hold the
// nominal posture (no region to control in).
struct ControllerExport {
  std::string study_name;
  std::vector<std::vector<std::string>> channel_muscles;  // per channel: the model's muscle names
  ControllerTable table;
  InterpolationError error;
};
// `progress(done, total)` is called as the grid's postures are solved (the table's part), from one
// thread at a time.
ControllerExport export_controller(const Model& model, const StudyPlan& plan, const ControllerSettings& settings, int case_id,
                                   int threads, const std::function<void(long, long)>& progress = {});

// An export's size before it runs (nothing solved): the grid's nodes, whose solutions (and case
// 1's) it holds whole; the cell centres it checks; and the bytes it holds at its peak beyond the
// model and writes (the JSON table, the C header, the error figure).
struct ControllerSize {
  long nodes = 0, cells = 0, channels = 0;
  double memory_bytes = 0, disk_bytes = 0;
};
ControllerSize controller_size(const Model& model, const StudyPlan& plan, int case_id);

}  // namespace trunkfes
