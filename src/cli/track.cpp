// `trunkfes track`: a recorded trunk motion (.sto/.mot), frame by frame: is
// the posture holdable with the case's channels, and with which excitations.
#include <cmath>
#include <iomanip>
#include <iostream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/report/study_outputs.hpp>
#include <trunkfes/study/study.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {

struct TrackOptions {
  std::vector<std::string> files;  // [STUDY] MOTION, as given
  std::string motion, study, out, pitch_column = "trunk_pitch", roll_column = "trunk_roll";
  int case_id = 1, threads = 0;
  bool degrees = false, radians = false;
};

// The motion's angle unit: its header's inDegrees line, or --degrees/--radians (which must agree
// with a header that has one; a usage error); none when neither says.
std::optional<AngleUnit> motion_angle_unit(const StorageTable& table, const TrackOptions& o) {
  std::optional<AngleUnit> given;
  if (o.degrees || o.radians) given = o.degrees ? AngleUnit::Degrees : AngleUnit::Radians;
  try {
    return table_angle_unit(table, given, o.motion, o.degrees ? "--degrees" : "--radians");
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

// Where the controls file goes: beside the frames' file, NAME_controls.sto.
std::filesystem::path controls_path_of(const std::string& frames_file) {
  const std::filesystem::path out(frames_file);
  return out.parent_path() / (out.stem().string() + "_controls.sto");
}

// Prints the frames as a table and returns them as the .sto file's rows (angles in degrees).
std::vector<std::vector<double>> print_frames(const TrackedMotion& t, const std::string& motion) {
  const std::size_t nch = t.c.channels.size();
  std::cout << "case " << t.c.id << " (" << t.c.name << "), " << t.frames.size() << " frames of " << motion << "\n";
  std::cout << std::fixed << std::setprecision(3) << std::right;
  std::cout << std::setw(10) << "time" << std::setw(9) << "pitch" << std::setw(9) << "roll"
            << "  holdable" << std::setw(10) << "load N";
  std::vector<int> width;  // a channel's column: its name, at least 6 wide
  for (const auto& ch : t.c.channels) width.push_back(std::max<int>(6, static_cast<int>(ch.name.size())));
  for (std::size_t k = 0; k < nch; ++k) std::cout << " " << std::setw(width[k]) << t.c.channels[k].name;
  std::cout << "\n";
  std::vector<std::vector<double>> rows;
  int holdable = 0;
  for (std::size_t f = 0; f < t.frames.size(); ++f) {
    const PostureSolution& s = t.frames[f];
    holdable += s.feasible;
    std::cout << std::setw(10) << t.time[f] << std::setw(9) << degrees_of(s.trunk_pitch) << std::setw(9)
              << degrees_of(s.trunk_roll) << (s.feasible ? "       yes" : "        no") << std::setw(10) << s.max_load;
    for (std::size_t k = 0; k < nch; ++k) {
      std::cout << " " << std::setw(width[k]);
      if (s.feasible)
        std::cout << s.excitation[static_cast<Eigen::Index>(k)];
      else
        std::cout << "-";
    }
    std::cout << "\n";
    // Unholdable frames carry holdable = 0 and zero excitations (OpenSim's tools read no "nan").
    std::vector<double> row = {t.time[f], degrees_of(s.trunk_pitch), degrees_of(s.trunk_roll), s.feasible ? 1.0 : 0.0,
                               s.max_load};
    for (std::size_t k = 0; k < nch; ++k) row.push_back(s.feasible ? s.excitation[static_cast<Eigen::Index>(k)] : 0.0);
    rows.push_back(row);
  }
  std::cout << holdable << " of " << t.frames.size() << " frames holdable\n";
  return rows;
}

// The frames as a .sto file and, beside it, OpenSim's controls (a forward simulation's input):
// every muscle's excitation at the holdable frames, at the motion's own times.
void write_tracked_motion(const TrackedMotion& t, const Model& model, const std::vector<std::vector<double>>& rows,
                          const std::string& out) {
  std::vector<std::string> cols = {"time", "trunk_pitch", "trunk_roll", "holdable", "max_hand_load"};
  for (const auto& ch : t.c.channels) cols.push_back(ch.name);
  write_file_atomically(out, storage_text("track_case_" + std::to_string(t.c.id), cols, rows, AngleUnit::Degrees));
  std::cout << "frames written to " << out << "\n";
  std::vector<std::vector<double>> controls;
  for (std::size_t f = 0; f < t.frames.size(); ++f) {
    if (!t.frames[f].feasible) continue;
    controls.push_back({t.time[f]});
    const std::vector<double> u = muscle_excitations(t.c, t.frames[f], model.muscles.size());
    controls.back().insert(controls.back().end(), u.begin(), u.end());
  }
  const std::filesystem::path controls_path = controls_path_of(out);
  write_file_atomically(controls_path,
                        controls_storage_text("track_case_" + std::to_string(t.c.id) + "_controls", model, controls));
  std::cout << "OpenSim controls (every muscle's excitation, holdable frames) written to " << controls_path.string() << "\n";
}

void run_track_command(const TrackOptions& o) {
  if (!o.out.empty()) {  // before the work
    check_output_file(o.out);
    check_output_file(controls_path_of(o.out));
  }
  StorageTable table = read_storage_file(o.motion);
  const std::optional<AngleUnit> angles = motion_angle_unit(table, o);
  const StudyDefinition study = read_study_file(o.study);
  check_case_option(o.case_id, study);  // before the model is loaded
  const Model model = load_study_model(study);
  print_model_warnings(model.warnings);
  const RecordedMotion motion{o.motion, std::move(table.columns), std::move(table.rows), angles};
  const StudyPlan plan = plan_study(model, study, {o.case_id});
  const TrackedMotion t =
      track_motion(model, plan, o.case_id, motion_frames(model, plan, motion, o.pitch_column, o.roll_column), o.threads);
  const std::vector<std::vector<double>> rows = print_frames(t, o.motion);
  const double d = kDegPerRad;
  if (t.from_coordinates) {
    std::cout << "posture from the motion's model coordinates (the study's [seated] sums); solved with the study's "
                 "pelvic-lumbar rhythm: the recorded pelvic pitch differs from it by up to "
              << t.worst_pelvic_pitch_difference * d << " deg\n";
  }
  if (!o.out.empty()) write_tracked_motion(t, model, rows, o.out);
}
}  // namespace

void add_track(CLI::App& app) {
  auto* cmd = app.add_subcommand("track",
                                 "Evaluate a recorded trunk motion (.sto/.mot) frame by frame: holdable or not, "
                                 "excitations, maximum hand load");
  auto o = std::make_shared<TrackOptions>();
  // The study first, as every command takes it, and optional as there: one file is the motion.
  cmd->add_option("FILES", o->files,
                  "[STUDY.toml] MOTION.mot: the study file (TOML; left out: the reference study installed with "
                  "trunkfes), then an OpenSim Storage file (.sto/.mot) with trunk pitch and roll columns, or with "
                  "model coordinates (e.g. inverse kinematics) from which the study's [seated] sums give them")
      ->expected(1, 2)
      ->required();
  cmd->add_option("--case", o->case_id, "Case id")->required();
  cmd->add_option("--pitch-column", o->pitch_column, "Column of trunk pitch (flexion positive)")->capture_default_str();
  cmd->add_option("--roll-column", o->roll_column, "Column of trunk roll (right lateral bend positive)")->capture_default_str();
  cmd->add_option("-o,--output", o->out,
                  "Write the frames as an OpenSim .sto file (angles in degrees), and beside it NAME_controls.sto: every "
                  "muscle's excitation at the holdable frames, for OpenSim's forward tools");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  auto* deg = cmd->add_flag("--degrees", o->degrees, "The motion's angles are in degrees (for a file with no inDegrees line)");
  cmd->add_flag("--radians", o->radians, "The motion's angles are in radians (for a file with no inDegrees line)")->excludes(deg);
  cmd->callback([o] {
    o->motion = o->files.back();
    if (o->files.size() == 2) o->study = o->files.front();
    resolve_study_argument(o->study);
    run_track_command(*o);
  });
}

}  // namespace trunkfes::cli
