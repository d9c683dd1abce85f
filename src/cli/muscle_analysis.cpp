// `trunkfes muscle-analysis`: OpenSim MuscleAnalysis-style tables for any model.
#include <cmath>
#include <iostream>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/posture/posture.hpp>
#include <trunkfes/statics/muscle_analysis.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {

double parse_number(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v)) throw InputError(what + ": '" + s + "' is not a finite number");
  return v;
}

// The library's message under the option that gave the name or the numbers.
template <class F>
auto for_option(const std::string& what, F f) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
}

struct Sweep {
  int coordinate = -1;
  std::vector<double> values;       // internal units
  std::vector<double> user_values;  // as the user wrote them (degrees or metres), for the tables
};

Sweep parse_sweep(const Model& m, const std::string& spec) {
  std::vector<std::string> parts;
  std::stringstream in(spec);
  for (std::string p; std::getline(in, p, ':');) parts.push_back(p);
  if (parts.size() != 4) throw InputError("--sweep '" + spec + "': expected COORD:FROM:TO:STEP");
  Sweep s;
  s.coordinate = for_option("--sweep", [&] { return settable_coordinate(m, parts[0]); });
  const double from = parse_number(parts[1], "--sweep FROM"), to = parse_number(parts[2], "--sweep TO"),
               step = parse_number(parts[3], "--sweep STEP");
  s.user_values = for_option("--sweep '" + spec + "'", [&] { return sweep_values(from, to, step); });
  for (double v : s.user_values) s.values.push_back(coordinate_value(m.coordinates[s.coordinate], v, AngleUnit::Degrees));
  return s;
}

// --set COORD=VALUE options: each coordinate index with its value (rad or m) and as given.
struct Held {
  std::vector<std::pair<int, double>> values;
  std::vector<double> user_values;
};
Held parse_held(const Model& model, const std::vector<std::string>& sets) {
  Held h;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--set '" + s + "': expected COORD=VALUE");
    const int c = for_option("--set", [&] { return settable_coordinate(model, s.substr(0, eq)); });
    h.user_values.push_back(parse_number(s.substr(eq + 1), "--set " + s.substr(0, eq)));
    h.values.emplace_back(c, coordinate_value(model.coordinates[c], h.user_values.back(), AngleUnit::Degrees));
  }
  // As posture: values outside the model's ranges are refused, not computed.
  std::vector<double> q = model.default_coordinates();
  for (const auto& [c, v] : h.values) q[static_cast<std::size_t>(c)] = v;
  apply_couplers(model, q);
  if (const std::string why = coordinate_range_error(model, q); !why.empty()) throw InputError("--set: " + why);
  return h;
}

// The three tables (muscles.csv, gravity.csv, wrapping_events.csv), headers first, a pose at a
// time. Columns: the held and swept coordinates as given, per muscle its state and moment arms
// about the free coordinates (and, with couplers, joint-level about every unlocked one).
// Moment arms (m) and generalized forces (N m) below 1e-12 are the rounding of a muscle or a
// weight that does not act about the coordinate (3.5e-18 m): written as 0.
std::string cleaned(double v) { return format_number(std::abs(v) < 1e-12 ? 0.0 : v); }

class AnalysisTables {
 public:
  AnalysisTables(const Model& model, const PoseWorkspace& ws, const Held& held, const Sweep& sweep)
      : model_(model),
        held_(held),
        sweep_(sweep),
        coupled_(!model.couplers.empty()),
        coupled_coordinates_(coupled_coordinates(model)) {
    for (const auto& [c, v] : held.values) shown_.push_back(c);
    if (sweep.coordinate >= 0) shown_.push_back(sweep.coordinate);
    for (std::size_t c = 0; c < model.coordinates.size(); ++c)
      if (!model.coordinates[c].locked && !model.coordinates[c].prescribed) unlocked_.push_back(static_cast<int>(c));
    header_pose(muscles);
    muscles << ",muscle,musculotendon_length_m,fiber_length_m,normalized_fiber_length,pennation_angle_deg,"
               "max_active_force_N,active_wraps";
    for (int f : ws.free) muscles << ",moment_arm_m:" << model.coordinates[f].name;
    if (coupled_)
      for (int c : unlocked_) muscles << ",joint_moment_arm_m:" << model.coordinates[c].name;
    for (int c : coupled_coordinates_) muscles << ",opensim_moment_arm_m:" << model.coordinates[c].name;
    muscles << "\n";
    header_pose(gravity);
    for (int f : ws.free) gravity << ",gravity:" << model.coordinates[f].name;
    if (coupled_)
      for (int c : unlocked_) gravity << ",joint_gravity:" << model.coordinates[c].name;
    gravity << "\n";
    events << "muscle,wrap_object,event,between_pose,and_pose\n";
  }

  void add_pose(std::size_t p, const PoseWorkspace& ws) {
    for (std::size_t m = 0; m < model_.muscles.size(); ++m) add_muscle_row(p, m, ws);
    pose_cells(gravity, p);
    for (Eigen::Index f = 0; f < ws.gravity_generalized.size(); ++f) gravity << "," << cleaned(ws.gravity_generalized[f]);
    if (coupled_)
      for (int c : unlocked_) gravity << "," << cleaned(ws.gravity_joint_level[c]);
    gravity << "\n";
  }

  void add_events(const std::vector<WrapEvent>& wrap_events) {
    for (const WrapEvent& e : wrap_events) {
      const Muscle& mu = model_.muscles[e.muscle];
      events << mu.name << "," << model_.wrap_objects[mu.wraps[e.wrap].wrap_object].name << "," << (e.on ? "on" : "off") << ","
             << e.before_pose << "," << e.after_pose << "\n";
    }
  }

  std::ostringstream muscles, gravity, events;

 private:
  void header_pose(std::ostringstream& s) const {
    s << "pose";
    for (int c : shown_) s << "," << model_.coordinates[c].name << (is_angle(model_.coordinates[c]) ? "_deg" : "_m");
  }
  void pose_cells(std::ostringstream& s, std::size_t p) const {
    s << p;
    for (double v : held_.user_values) s << "," << format_number(v);
    if (sweep_.coordinate >= 0) s << "," << format_number(sweep_.user_values[p]);
  }
  void add_muscle_row(std::size_t p, std::size_t m, const PoseWorkspace& ws) {
    const Muscle& mu = model_.muscles[m];
    const MusculotendonState st = musculotendon_state(mu, ws.geometry.length[m]);
    pose_cells(muscles, p);
    muscles << "," << mu.name << "," << format_number(st.musculotendon_length) << "," << format_number(st.fiber_length) << ","
            << format_number(st.normalized_fiber_length) << "," << format_number(st.pennation_angle * kDegPerRad) << ","
            << format_number(st.max_active_force) << ",";
    const auto& active = ws.geometry.paths[m].wrap_active;
    bool first = true;
    for (std::size_t w = 0; w < active.size(); ++w)
      if (active[w]) {
        muscles << (first ? "" : "+") << model_.wrap_objects[mu.wraps[w].wrap_object].name;
        first = false;
      }
    for (Eigen::Index f = 0; f < ws.moment_arm_generalized.cols(); ++f)
      muscles << "," << cleaned(ws.moment_arm_generalized(static_cast<Eigen::Index>(m), f));
    if (coupled_)
      for (int c : unlocked_) muscles << "," << cleaned(ws.geometry.moment_arm(static_cast<Eigen::Index>(m), c));
    for (int c : coupled_coordinates_) {
      const double r = opensim_coupled_moment_arm(model_, ws, static_cast<int>(m), c);
      muscles << "," << (std::isnan(r) ? "" : cleaned(r));
    }
    muscles << "\n";
  }

  const Model& model_;
  const Held& held_;
  const Sweep& sweep_;
  const bool coupled_;
  const std::vector<int> coupled_coordinates_;  // OpenSim's moment arm about each (see opensim_coupled_moment_arm)
  std::vector<int> shown_;                      // coordinates that are set or swept
  std::vector<int> unlocked_;                   // every coordinate that is not locked or prescribed
};

}  // namespace

void add_muscle_analysis(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "muscle-analysis",
      "Musculotendon length, fibre length, pennation, maximum active force and moment arms of every muscle, and the "
      "generalized gravity forces, at one pose or along a sweep (as OpenSim's MuscleAnalysis)");
  struct Options {
    std::string file, out = "muscle_analysis", sweep;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file, "OpenSim 4 model (.osim)")->required();
  cmd->add_option("--set", o->sets, "COORD=VALUE (degrees for rotational coordinates, metres otherwise); repeatable");
  cmd->add_option("--sweep", o->sweep, "COORD:FROM:TO:STEP, same units as --set");
  cmd->add_option("-o,--output", o->out, "Output folder (muscles.csv, gravity.csv, wrapping_events.csv)");
  cmd->callback([o] {
    const Model model = load_model(o->file);
    ResultsFolder folder(o->out, {o->file});  // checked before the work; filled, then swapped in whole
    const Held held = parse_held(model, o->sets);
    Sweep sweep;
    if (!o->sweep.empty()) sweep = parse_sweep(model, o->sweep);
    const std::size_t poses = sweep.coordinate >= 0 ? sweep.values.size() : 1;
    PoseWorkspace ws = make_pose_workspace(model);
    AnalysisTables tables(model, ws, held, sweep);
    tables.add_events(run_muscle_analysis(model, held.values, sweep.coordinate, sweep.values, ws,
                                          [&](std::size_t p, const PoseWorkspace& w) { tables.add_pose(p, w); }));
    write_file_atomically(folder.staging() / "muscles.csv", tables.muscles.str());
    write_file_atomically(folder.staging() / "gravity.csv", tables.gravity.str());
    write_file_atomically(folder.staging() / "wrapping_events.csv", tables.events.str());
    folder.commit();
    const std::filesystem::path& dir = folder.target();
    std::cout << "muscle-analysis: " << model.muscles.size() << " muscles x " << poses << " pose(s), " << ws.free.size()
              << " free coordinates -> " << (dir / "muscles.csv").string() << ", " << (dir / "gravity.csv").string() << ", "
              << (dir / "wrapping_events.csv").string() << "\n";
    for (const auto& w : model.warnings) std::cout << "warning: " << w << "\n";
  });
}

}  // namespace trunkfes::cli
