// `trunkfes muscle-analysis`: OpenSim MuscleAnalysis-style tables for any model.
#include <cmath>
#include <iostream>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/model/error.hpp>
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
    std::vector<std::pair<int, double>> fixed;
    std::vector<double> fixed_user;
    for (const std::string& s : o->sets) {
      const auto eq = s.find('=');
      if (eq == std::string::npos) throw InputError("--set '" + s + "': expected COORD=VALUE");
      const int c = for_option("--set", [&] { return settable_coordinate(model, s.substr(0, eq)); });
      fixed_user.push_back(parse_number(s.substr(eq + 1), "--set " + s.substr(0, eq)));
      fixed.emplace_back(c, coordinate_value(model.coordinates[c], fixed_user.back(), AngleUnit::Degrees));
    }
    Sweep sweep;
    if (!o->sweep.empty()) sweep = parse_sweep(model, o->sweep);
    const std::size_t poses = sweep.coordinate >= 0 ? sweep.values.size() : 1;

    PoseWorkspace ws = make_pose_workspace(model);
    std::vector<int> shown_coords;  // coordinates that vary or are set
    for (const auto& [c, v] : fixed) shown_coords.push_back(c);
    if (sweep.coordinate >= 0) shown_coords.push_back(sweep.coordinate);
    std::vector<int> unlocked;  // every coordinate that is not locked or prescribed
    for (std::size_t c = 0; c < model.coordinates.size(); ++c)
      if (!model.coordinates[c].locked && !model.coordinates[c].prescribed) unlocked.push_back(static_cast<int>(c));
    const bool coupled = !model.couplers.empty();

    std::ostringstream muscles, gravity, events;
    auto header_pose = [&](std::ostringstream& s) {
      s << "pose";
      for (int c : shown_coords) s << "," << model.coordinates[c].name << (is_angle(model.coordinates[c]) ? "_deg" : "_m");
    };
    header_pose(muscles);
    muscles << ",muscle,musculotendon_length_m,fiber_length_m,normalized_fiber_length,pennation_angle_deg,"
               "max_active_force_N,active_wraps";
    for (int f : ws.free) muscles << ",moment_arm_m:" << model.coordinates[f].name;
    if (coupled)
      for (int c : unlocked) muscles << ",joint_moment_arm_m:" << model.coordinates[c].name;
    muscles << "\n";
    header_pose(gravity);
    for (int f : ws.free) gravity << ",gravity:" << model.coordinates[f].name;
    if (coupled)
      for (int c : unlocked) gravity << ",joint_gravity:" << model.coordinates[c].name;
    gravity << "\n";
    events << "muscle,wrap_object,event,between_pose,and_pose\n";

    auto row = [&](std::size_t p, const PoseWorkspace& ws) {
      auto pose_cells = [&](std::ostringstream& s) {
        s << p;
        for (double v : fixed_user) s << "," << format_number(v);
        if (sweep.coordinate >= 0) s << "," << format_number(sweep.user_values[p]);
      };
      for (std::size_t m = 0; m < model.muscles.size(); ++m) {
        const Muscle& mu = model.muscles[m];
        const MusculotendonState st = musculotendon_state(mu, ws.geometry.length[m]);
        pose_cells(muscles);
        muscles << "," << mu.name << "," << format_number(st.musculotendon_length) << "," << format_number(st.fiber_length) << ","
                << format_number(st.normalized_fiber_length) << "," << format_number(st.pennation_angle * 180.0 / M_PI) << ","
                << format_number(st.max_active_force) << ",";
        const auto& active = ws.geometry.paths[m].wrap_active;
        bool first = true;
        for (std::size_t w = 0; w < active.size(); ++w)
          if (active[w]) {
            muscles << (first ? "" : "+") << model.wrap_objects[mu.wraps[w].wrap_object].name;
            first = false;
          }
        for (Eigen::Index f = 0; f < ws.moment_arm_generalized.cols(); ++f)
          muscles << "," << format_number(ws.moment_arm_generalized(static_cast<Eigen::Index>(m), f));
        if (coupled)
          for (int c : unlocked) muscles << "," << format_number(ws.geometry.moment_arm(static_cast<Eigen::Index>(m), c));
        muscles << "\n";
      }
      pose_cells(gravity);
      for (Eigen::Index f = 0; f < ws.gravity_generalized.size(); ++f) gravity << "," << format_number(ws.gravity_generalized[f]);
      if (coupled)
        for (int c : unlocked) gravity << "," << format_number(ws.gravity_joint_level[c]);
      gravity << "\n";
    };
    for (const WrapEvent& e : run_muscle_analysis(model, fixed, sweep.coordinate, sweep.values, ws, row)) {
      const Muscle& mu = model.muscles[e.muscle];
      events << mu.name << "," << model.wrap_objects[mu.wraps[e.wrap].wrap_object].name << "," << (e.on ? "on" : "off") << ","
             << e.before_pose << "," << e.after_pose << "\n";
    }
    write_file_atomically(folder.staging() / "muscles.csv", muscles.str());
    write_file_atomically(folder.staging() / "gravity.csv", gravity.str());
    write_file_atomically(folder.staging() / "wrapping_events.csv", events.str());
    folder.commit();
    const std::filesystem::path& dir = folder.target();
    std::cout << "muscle-analysis: " << model.muscles.size() << " muscles x " << poses << " pose(s), " << ws.free.size()
              << " free coordinates -> " << (dir / "muscles.csv").string() << ", " << (dir / "gravity.csv").string() << ", "
              << (dir / "wrapping_events.csv").string() << "\n";
    for (const auto& w : model.warnings) std::cout << "warning: " << w << "\n";
  });
}

}  // namespace trunkfes::cli
