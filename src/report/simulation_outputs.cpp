// The folder of `trunkfes simulate` (simulation_outputs.hpp).
#include <trunkfes/report/simulation_outputs.hpp>

#include <nlohmann/json.hpp>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/report/controller_outputs.hpp>
#include <trunkfes/report/plot.hpp>

namespace trunkfes {
namespace {

std::string motion_text(const SimulationRun& run) {
  std::vector<std::string> columns = {"time"};
  for (const Coordinate& c : run.model.coordinates) columns.push_back(c.name);
  std::vector<std::vector<double>> rows;
  for (const SimulationFrame& f : run.result.frames) {
    std::vector<double>& row = rows.emplace_back(1, f.time);
    // In degrees where OpenSim's readers take degrees (inDegrees=yes), as it writes them; the rest SI.
    for (std::size_t k = 0; k < f.coordinates.size(); ++k)
      row.push_back(opensim_reads_as_degrees(run.model, static_cast<int>(k)) ? f.coordinates[k] * kDegPerRad : f.coordinates[k]);
  }
  return storage_text(run.scenario.name, columns, rows, AngleUnit::Degrees);
}

std::string excitations_text(const SimulationRun& run) {
  std::vector<std::string> columns = {"time"};
  for (const Channel& ch : run.table.c.channels) columns.push_back(ch.name);
  for (const Channel& ch : run.table.c.channels) columns.push_back(ch.name + "_activation");
  std::vector<std::vector<double>> rows;
  for (const SimulationFrame& f : run.result.frames) {
    std::vector<double>& row = rows.emplace_back(1, f.time);
    row.insert(row.end(), f.excitation.begin(), f.excitation.end());
    row.insert(row.end(), f.activation.begin(), f.activation.end());
  }
  return storage_text(run.scenario.name + "_excitations", columns, rows, AngleUnit::Radians);
}

std::string forces_text(const SimulationRun& run) {
  std::vector<std::string> columns = {"time"};
  for (const Channel& ch : run.table.c.channels)
    for (int m : ch.muscles) columns.push_back(run.model.muscles[static_cast<std::size_t>(m)].name);
  std::vector<std::vector<double>> rows;
  for (const SimulationFrame& f : run.result.frames) {
    std::vector<double>& row = rows.emplace_back(1, f.time);
    row.insert(row.end(), f.muscle_force.begin(), f.muscle_force.end());
  }
  return storage_text(run.scenario.name + "_forces", columns, rows, AngleUnit::Radians);
}

std::string posture_text(const SimulationRun& run) {
  const std::vector<std::string> columns = {"time",
                                            "trunk_pitch",
                                            "trunk_roll",
                                            "desired_pitch",
                                            "desired_roll",
                                            "outside_region",
                                            "seat_acceleration_forward",
                                            "seat_acceleration_up",
                                            "seat_acceleration_right",
                                            "shoulder_push_forward",
                                            "shoulder_push_up",
                                            "shoulder_push_right"};
  std::vector<std::vector<double>> rows;
  const double d = kDegPerRad;
  for (const SimulationFrame& f : run.result.frames)
    rows.push_back({f.time, f.pitch * d, f.roll * d, f.desired_pitch * d, f.desired_roll * d, f.outside_region ? 1.0 : 0.0,
                    f.seat_acceleration.x(), f.seat_acceleration.y(), f.seat_acceleration.z(), f.shoulder_push.x(),
                    f.shoulder_push.y(), f.shoulder_push.z()});
  return storage_text(run.scenario.name + "_posture", columns, rows, AngleUnit::Degrees);
}

nlohmann::ordered_json file_json(const std::string& file, const std::string& text) {
  return {{"file", file}, {"fnv1a64", fnv1a64_hex(text)}};
}

nlohmann::ordered_json simulation_json(const SimulationRun& run, const SimulationProvenance& p) {
  const SimulationResult& r = run.result;
  const ClosedLoopSettings& c = run.settings.closed_loop;
  const double d = kDegPerRad;
  nlohmann::ordered_json j;
  j["format"] = "trunkfes-simulation";
  j["trunkfes"] = TRUNKFES_VERSION;
  j["study"] = file_json(p.study_file, p.study_text);
  j["model"] = file_json(p.model_file, p.model_text);
  j["scenario"] = file_json(p.scenario_file, p.scenario_text);
  j["scenario"]["name"] = run.scenario.name;
  j["case"] = {{"id", run.table.c.id}, {"name", run.table.c.name}};
  j["verdict"] = r.fell ? "fell" : "held";
  j["fell_at_s"] = r.fell ? nlohmann::ordered_json(r.fell_at) : nlohmann::ordered_json(nullptr);
  // A desired posture outside the table's region: held or not, the table answered with its
  // nearest region node there, and the verdict says so.
  j["desired_outside_region"] = {{"frames", r.frames_outside_region},
                                 {"first_at_s", r.frames_outside_region > 0 ? nlohmann::ordered_json(r.first_outside_region_at)
                                                                            : nlohmann::ordered_json(nullptr)}};
  j["simulated_s"] = r.frames.empty() ? 0.0 : r.frames.back().time;
  j["tracking_error_deg"] = {{"max_pitch", r.max_pitch_error * d},
                             {"max_roll", r.max_roll_error * d},
                             {"rms_pitch", r.rms_pitch_error * d},
                             {"rms_roll", r.rms_roll_error * d}};
  j["settings"] = {{"controller_rate_hz", 1.0 / c.controller_period},
                   {"pitch_frequency_hz", c.gains.pitch_frequency_hz},
                   {"pitch_damping_ratio", c.gains.pitch_damping_ratio},
                   {"roll_frequency_hz", c.gains.roll_frequency_hz},
                   {"roll_damping_ratio", c.gains.roll_damping_ratio},
                   {"fall_limit_deg", degrees_of(c.fall_limit)},  // 30, not 29.999999999999996
                   {"dof_damping", run.settings.dof_damping},
                   {"activation_time_ms", run.settings.activation_time * 1000},
                   {"deactivation_time_ms", run.settings.deactivation_time * 1000},
                   {"coupled_levels", run.settings.rigid_coupled_levels ? "rigid" : "tissue"}};
  return j;
}

void write_figures(const SimulationRun& run, const std::filesystem::path& dir) {
  std::vector<double> t, pitch, roll, pitch_d, roll_d, e_pitch, e_roll;
  for (const SimulationFrame& f : run.result.frames) {
    t.push_back(f.time);
    pitch.push_back(f.pitch * kDegPerRad);
    roll.push_back(f.roll * kDegPerRad);
    pitch_d.push_back(f.desired_pitch * kDegPerRad);
    roll_d.push_back(f.desired_roll * kDegPerRad);
    e_pitch.push_back(pitch.back() - pitch_d.back());
    e_roll.push_back(roll.back() - roll_d.back());
  }
  const std::string what =
      run.scenario.name + ", case " + std::to_string(run.table.c.id) + ": " + (run.result.fell ? "fell" : "held");
  LinePlot error{"Tracking error (" + what + ")", "time (s)", "measured - desired (deg)", {}, {}, {}, {}, {}, {}, false};
  error.series.emplace_back("trunk pitch", t, e_pitch);
  error.series.emplace_back("trunk roll", t, e_roll, PlotStyle::Dashed);
  write_line_plot(error, dir / "tracking_error");
  LinePlot posture{"Trunk posture (" + what + ")", "time (s)", "angle (deg)", {}, {}, {}, {}, {}, {}, false};
  posture.series.emplace_back("pitch", t, pitch);
  posture.series.emplace_back("desired pitch", t, pitch_d, PlotStyle::Dashed);
  posture.series.emplace_back("roll", t, roll);
  posture.series.emplace_back("desired roll", t, roll_d, PlotStyle::Dashed);
  write_line_plot(posture, dir / "posture");
}

}  // namespace

void write_simulation_outputs(const SimulationRun& run, const SimulationProvenance& p, const std::filesystem::path& dir) {
  write_file_atomically(dir / "motion.mot", motion_text(run));
  write_file_atomically(dir / "excitations.sto", excitations_text(run));
  write_file_atomically(dir / "forces.sto", forces_text(run));
  write_file_atomically(dir / "posture.sto", posture_text(run));
  write_file_atomically(dir / "simulation.json", simulation_json(run, p).dump(1) + "\n");
  if (p.figures) write_figures(run, dir);
}

}  // namespace trunkfes
