// trunkfes.export_controller and trunkfes.simulate: one case's lookup table, and the closed loop
// that runs it on the seated dynamics, as `trunkfes export-controller` and `trunkfes simulate`.
#include <limits>

#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/closed_loop.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/setup/scenario_file.hpp>
#include <trunkfes/study/study.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {
namespace {

struct PyControllerResult {
  std::shared_ptr<const ControllerExport> x;

  // A row per grid node: its posture, whether the case holds it and whether it is in the region,
  // each channel's excitation there (0 outside the region, as the table holds it).
  PyTable nodes() const {
    const ControllerTable& t = x->table;
    const std::size_t nr = t.roll_deg.size(), nch = t.channels();
    std::vector<double> pitch, roll;
    std::vector<bool> feasible, region;
    std::vector<std::vector<double>> u(nch);
    for (std::size_t g = 0; g < t.feasible.size(); ++g) {
      pitch.push_back(t.pitch_deg[g / nr]);
      roll.push_back(t.roll_deg[g % nr]);
      feasible.push_back(t.feasible[g] != 0);
      region.push_back(t.region[g] != 0);
      for (std::size_t k = 0; k < nch; ++k) u[k].push_back(t.excitation[g * nch + k]);
    }
    PyTable table;
    table.add_numbers("pitch_deg", pitch);
    table.add_numbers("roll_deg", roll);
    table.add_flags("feasible", feasible);
    table.add_flags("region", region);
    for (std::size_t k = 0; k < nch; ++k) table.add_numbers("excitation:" + t.c.channels[k].name, u[k]);
    return table;
  }

  // The table's excitations as [channel, pitch, roll].
  py::array_t<double> excitation() const {
    const ControllerTable& t = x->table;
    const std::size_t np = t.pitch_deg.size(), nr = t.roll_deg.size(), nch = t.channels();
    py::array_t<double> out({static_cast<py::ssize_t>(nch), static_cast<py::ssize_t>(np), static_cast<py::ssize_t>(nr)});
    auto e = out.mutable_unchecked<3>();
    for (std::size_t g = 0; g < np * nr; ++g)
      for (std::size_t k = 0; k < nch; ++k)
        e(static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(g / nr), static_cast<py::ssize_t>(g % nr)) =
            t.excitation[g * nch + k];
    return out;
  }

  py::dict interpolation_error() const {
    const InterpolationError& e = x->error;
    return py::dict("max"_a = e.max, "rms"_a = e.rms, "max_moment_residual_Nm"_a = e.max_moment_residual,
                    "cells_checked"_a = e.cells_checked, "cells_exact_infeasible"_a = e.cells_exact_infeasible,
                    "channel_max"_a = as_array(e.channel_max), "channel_rms"_a = as_array(e.channel_rms));
  }
};

// The study, case and model a table or a simulation starts from, checked as the command line checks them.
struct CaseRun {
  PyModel model;
  StudyPlan plan;
};
CaseRun plan_case(const PyStudy& study, int case_id, int threads, const std::optional<PyModel>& model,
                  const std::string& function) {
  check_threads(function, threads);
  find_case(*study.study, case_id);  // an unknown case: InputError naming the study file
  PyModel m = model_of(study, model);
  StudyPlan plan = plan_study(*m.model, *study.study, {case_id});
  return {std::move(m), std::move(plan)};
}

PyControllerResult export_table(const PyStudy& study, int case_id, int threads, const std::optional<PyModel>& model, bool force,
                                const std::optional<py::function>& progress) {
  const CaseRun run = plan_case(study, case_id, threads, model, "export_controller");
  const ControllerSize z = controller_size(*run.model.model, run.plan, case_id);
  refuse_unless_it_fits("export_controller: case " + std::to_string(case_id) + " (" + std::to_string(z.nodes) + " nodes)",
                        z.memory_bytes, force, "coarsen the grid");
  py::gil_scoped_release release;
  return {std::make_shared<const ControllerExport>(
      export_controller(*run.model.model, run.plan, study.study->controller, case_id, threads, progress_callback(progress)))};
}

struct PySimulationResult {
  std::shared_ptr<const SimulationResult> result;
  std::shared_ptr<const Model> model;
  Case c;

  // A row per controller period (and the end): the posture and the desired one (deg), whether the
  // desired one lay outside the table's region, each channel's excitation and activation, each
  // case muscle's force (N).
  PyTable frames() const {
    const auto& f = result->frames;
    std::vector<double> time, pitch, roll, desired_pitch, desired_roll;
    std::vector<bool> outside;
    const std::size_t nch = c.channels.size();
    std::vector<int> muscles;  // the case's, in channel order (SimulationFrame::muscle_force's)
    for (const Channel& ch : c.channels) muscles.insert(muscles.end(), ch.muscles.begin(), ch.muscles.end());
    std::vector<std::vector<double>> u(nch), a(nch), force(muscles.size());
    // Degrees as simulate's files give them (x * 180/pi: a long run's frames are too many for the
    // shortest-decimal conversion).
    for (const SimulationFrame& s : f) {
      time.push_back(s.time);
      pitch.push_back(s.pitch * kDegPerRad);
      roll.push_back(s.roll * kDegPerRad);
      desired_pitch.push_back(s.desired_pitch * kDegPerRad);
      desired_roll.push_back(s.desired_roll * kDegPerRad);
      outside.push_back(s.outside_region);
      for (std::size_t k = 0; k < nch; ++k) {
        u[k].push_back(s.excitation[static_cast<Eigen::Index>(k)]);
        a[k].push_back(s.activation[static_cast<Eigen::Index>(k)]);
      }
      for (std::size_t k = 0; k < force.size(); ++k) force[k].push_back(s.muscle_force[static_cast<Eigen::Index>(k)]);
    }
    PyTable t;
    t.add_numbers("time", time);
    t.add_numbers("pitch_deg", pitch);
    t.add_numbers("roll_deg", roll);
    t.add_numbers("desired_pitch_deg", desired_pitch);
    t.add_numbers("desired_roll_deg", desired_roll);
    t.add_flags("outside_region", outside);
    for (std::size_t k = 0; k < nch; ++k) t.add_numbers("excitation:" + c.channels[k].name, u[k]);
    for (std::size_t k = 0; k < nch; ++k) t.add_numbers("activation:" + c.channels[k].name, a[k]);
    for (std::size_t k = 0; k < force.size(); ++k)
      t.add_numbers("force_N:" + model->muscles[static_cast<std::size_t>(muscles[k])].name, force[k]);
    return t;
  }

  // Every model coordinate per frame, [frame, coordinate]: angles in degrees, translations in m.
  py::array_t<double> coordinates() const {
    const auto& f = result->frames;
    const std::size_t nq = model->coordinates.size();
    py::array_t<double> out({static_cast<py::ssize_t>(f.size()), static_cast<py::ssize_t>(nq)});
    auto q = out.mutable_unchecked<2>();
    for (std::size_t i = 0; i < f.size(); ++i)
      for (std::size_t k = 0; k < nq; ++k)
        q(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) =
            f[i].coordinates[k] * (is_angle(model->coordinates[k]) ? kDegPerRad : 1.0);
    return out;
  }
};

PySimulationResult simulate(const PyStudy& study, int case_id, const std::string& scenario_path, int threads,
                            const std::optional<PyModel>& model, bool force, const std::optional<py::function>& progress) {
  check_threads("simulate", threads);
  const Scenario scenario = read_scenario_file(scenario_path);
  const CaseRun run = plan_case(study, case_id, threads, model, "simulate");
  const Model& mm = *run.model.model;
  const SimulationSettings& settings = study.study->simulation;
  const Case& c = find_case_result(run.plan.header, case_id).c;
  const double bytes =
      controller_size(mm, run.plan, case_id).memory_bytes + simulation_size(mm, c, scenario, settings.closed_loop).memory_bytes;
  refuse_unless_it_fits("simulate: case " + std::to_string(case_id) + ", scenario '" + scenario.name + "'", bytes, force,
                        "shorten the scenario, lengthen controller_period_s, or coarsen the grid");
  py::gil_scoped_release release;
  const ControllerExport x = export_controller(mm, run.plan, study.study->controller, case_id, threads);
  auto r = std::make_shared<const SimulationResult>(simulate_closed_loop(
      mm, run.plan.setup, x.table, scenario, settings.closed_loop, dynamics_settings(settings), progress_callback(progress)));
  return {r, run.model.model, x.table.c};
}

}  // namespace

namespace {
void bind_controller(py::module_& m) {
  py::class_<PyControllerResult>(m, "ControllerResult", "One case's lookup table over the grid (trunkfes export-controller).")
      .def_property_readonly(
          "case_id", [](const PyControllerResult& r) { return r.x->table.c.id; }, "The case the table holds.")
      .def_property_readonly(
          "channel_names", [](const PyControllerResult& r) { return names_of(r.x->table.c.channels); },
          "The case's channels, the first index of excitation.")
      .def_property_readonly(
          "channel_muscles", [](const PyControllerResult& r) { return r.x->channel_muscles; },
          "Per channel, the model muscles it stimulates.")
      .def_property_readonly(
          "pitch_deg", [](const PyControllerResult& r) { return as_array(r.x->table.pitch_deg); },
          "The table's pitch nodes (deg).")
      .def_property_readonly(
          "roll_deg", [](const PyControllerResult& r) { return as_array(r.x->table.roll_deg); }, "The table's roll nodes (deg).")
      .def_property_readonly(
          "feasible",
          [](const PyControllerResult& r) {
            const ControllerTable& t = r.x->table;
            return as_bool_grid(t.feasible, t.pitch_deg.size(), t.roll_deg.size());
          },
          "Where the case holds the posture, [pitch, roll].")
      .def_property_readonly(
          "region",
          [](const PyControllerResult& r) {
            const ControllerTable& t = r.x->table;
            return as_bool_grid(t.region, t.pitch_deg.size(), t.roll_deg.size());
          },
          "The controller's region, [pitch, roll]: the held postures 4-connected to the nominal one.")
      .def_property_readonly("excitation", &PyControllerResult::excitation,
                             "The table, [channel, pitch, roll]: the study's excitations in the region, 0 outside.")
      .def_property_readonly(
          "mirror_roll", [](const PyControllerResult& r) { return r.x->table.mirror_roll; },
          "Whether negative rolls are the mirror of positive ones (a one-sided grid on a symmetric model).")
      .def_property_readonly(
          "mirror_reason", [](const PyControllerResult& r) { return r.x->table.mirror_reason; },
          "Why the roll is not mirrored, when it is not.")
      .def_property_readonly("interpolation_error", &PyControllerResult::interpolation_error,
                             "The table interpolated at every cell centre against the exact solve there: max, rms "
                             "(excitation, 0-1), max_moment_residual_Nm, cells_checked, cells_exact_infeasible, and "
                             "per channel channel_max and channel_rms.")
      .def_property_readonly("nodes", &PyControllerResult::nodes,
                             "A row per node: pitch_deg, roll_deg, feasible, region, excitation:CHANNEL.")
      .def(
          "to_pandas", [](const PyControllerResult& r) { return py::cast(r.nodes()).attr("to_pandas")(); },
          "The nodes as a pandas.DataFrame.");
  m.def("export_controller", &export_table, "study"_a, "case"_a, "threads"_a = 0, "model"_a = py::none(), "force"_a = false,
        "progress"_a = py::none(),
        "One case's excitations over the study's grid as a controller's lookup table, with its interpolation error, "
        "as trunkfes export-controller (which also writes it as JSON and C). threads 0 (every core) to 256; a table "
        "estimated to need more memory than is available raises InputError unless force=True; progress(done, total) "
        "is called as postures finish. The GIL is released while it runs.");
}

void bind_simulation(py::module_& m) {
  py::class_<PySimulationResult>(m, "SimulationResult",
                                 "A scenario run in closed loop on the seated dynamics (trunkfes simulate).")
      .def_property_readonly("frames", &PySimulationResult::frames,
                             "A row per controller period and the end: time (s), pitch_deg, roll_deg, desired_pitch_deg, "
                             "desired_roll_deg, outside_region, excitation:CHANNEL, activation:CHANNEL, force_N:MUSCLE.")
      .def_property_readonly("coordinates", &PySimulationResult::coordinates,
                             "Every model coordinate per frame, [frame, coordinate]: angles in degrees, translations in m.")
      .def_property_readonly(
          "coordinate_names", [](const PySimulationResult& r) { return names_of(r.model->coordinates); },
          "The columns of coordinates.")
      .def_property_readonly(
          "channel_names", [](const PySimulationResult& r) { return names_of(r.c.channels); }, "The case's channels.")
      .def_property_readonly(
          "fell", [](const PySimulationResult& r) { return r.result->fell; },
          "Whether the trunk went past the scenario's fall limit from the desired posture.")
      .def_property_readonly(
          "fell_at",
          [](const PySimulationResult& r) {
            return r.result->fell ? r.result->fell_at : std::numeric_limits<double>::quiet_NaN();
          },
          "When it fell (s); NaN when it did not.")
      .def_property_readonly(
          "tracking_error_deg",
          [](const PySimulationResult& r) {
            const SimulationResult& s = *r.result;
            return py::dict("max_pitch"_a = degrees_of(s.max_pitch_error), "rms_pitch"_a = degrees_of(s.rms_pitch_error),
                            "max_roll"_a = degrees_of(s.max_roll_error), "rms_roll"_a = degrees_of(s.rms_roll_error));
          },
          "|desired - measured| over the frames (deg), as simulation.json: max_pitch, rms_pitch, max_roll, rms_roll.")
      .def_property_readonly(
          "frames_outside_region", [](const PySimulationResult& r) { return r.result->frames_outside_region; },
          "Frames whose desired posture lay outside the table's region (the nearest region node's excitations used).")
      .def_property_readonly(
          "first_outside_region_at", [](const PySimulationResult& r) { return r.result->first_outside_region_at; },
          "The time of the first such frame (s); NaN when none.")
      .def(
          "to_pandas", [](const PySimulationResult& r) { return py::cast(r.frames()).attr("to_pandas")(); },
          "The frames as a pandas.DataFrame.");
  m.def("simulate", &simulate, "study"_a, "case"_a, "scenario"_a, "threads"_a = 0, "model"_a = py::none(), "force"_a = false,
        "progress"_a = py::none(),
        "Runs a scenario file (TOML: waypoints, pushes) in closed loop: the case's lookup table plus the study's "
        "[simulation] feedback on the seated forward dynamics, as trunkfes simulate. threads (for the table) 0 to 256; "
        "a run estimated to need more memory than is available raises InputError unless force=True; "
        "progress(done, total) is called as controller periods finish. The GIL is released while it runs.");
}
}  // namespace

void bind_dynamics(py::module_& m) {
  bind_controller(m);
  bind_simulation(m);
}

}  // namespace trunkfes::python
