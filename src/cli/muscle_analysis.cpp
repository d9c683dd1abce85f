// `trunkfes muscle-analysis`: OpenSim MuscleAnalysis-style tables for any model.
#include <cmath>
#include <iostream>
#include <sstream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/statics/statics.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {

bool is_angle(const Coordinate& c) { return c.motion_type != MotionType::Translational; }
double from_user(const Coordinate& c, double v) { return is_angle(c) ? v * M_PI / 180.0 : v; }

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

int settable_coordinate(const Model& m, const std::string& name, const std::string& what) {
  const int c = m.find_coordinate(name);
  if (c < 0) throw InputError(what + ": the model has no coordinate '" + name + "'");
  if (m.coordinates[c].coupler >= 0)
    throw InputError(what + ": coordinate '" + name + "' is driven by a coupler; set " +
                     m.coordinates[m.couplers[m.coordinates[c].coupler].independent].name + " instead");
  return c;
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
  s.coordinate = settable_coordinate(m, parts[0], "--sweep");
  const Coordinate& c = m.coordinates[s.coordinate];
  const double from = parse_number(parts[1], "--sweep FROM"), to = parse_number(parts[2], "--sweep TO"),
               step = parse_number(parts[3], "--sweep STEP");
  if (!(step > 0)) throw InputError("--sweep '" + spec + "': STEP must be positive");
  if (to < from) throw InputError("--sweep '" + spec + "': TO is smaller than FROM (empty sweep)");
  const long n = std::lround(std::floor((to - from) / step + 1e-9)) + 1;
  if (n > 1000000) throw InputError("--sweep '" + spec + "': more than 10^6 poses");
  for (long i = 0; i < n; ++i) {
    s.user_values.push_back(from + step * static_cast<double>(i));
    s.values.push_back(from_user(c, s.user_values.back()));
  }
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
      const int c = settable_coordinate(model, s.substr(0, eq), "--set");
      fixed_user.push_back(parse_number(s.substr(eq + 1), "--set " + s.substr(0, eq)));
      fixed.emplace_back(c, from_user(model.coordinates[c], fixed_user.back()));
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

    std::vector<std::vector<unsigned char>> last_wraps(model.muscles.size());
    for (std::size_t p = 0; p < poses; ++p) {
      auto values = fixed;
      if (sweep.coordinate >= 0) values.emplace_back(sweep.coordinate, sweep.values[p]);
      set_coordinates(model, ws.kin, values);
      evaluate_pose(model, ws);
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
        if (p > 0)
          for (std::size_t w = 0; w < active.size(); ++w)
            if (active[w] != last_wraps[m][w])
              events << mu.name << "," << model.wrap_objects[mu.wraps[w].wrap_object].name << "," << (active[w] ? "on" : "off")
                     << "," << p - 1 << "," << p << "\n";
        last_wraps[m] = active;
      }
      pose_cells(gravity);
      for (Eigen::Index f = 0; f < ws.gravity_generalized.size(); ++f) gravity << "," << format_number(ws.gravity_generalized[f]);
      if (coupled)
        for (int c : unlocked) gravity << "," << format_number(ws.gravity_joint_level[c]);
      gravity << "\n";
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
