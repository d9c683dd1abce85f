// trunkfes.Study, Seated and StudyResult: a study file, its single postures and its grid run.
#include <omp.h>

#include <algorithm>
#include <deque>
#include <functional>
#include <limits>

#include <trunkfes/io/machine.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/setup/study_run.hpp>
#include <trunkfes/study/study.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {

// The study's strength profile applies to either model ([subject] strength).
PyModel model_of(const PyStudy& s, const std::optional<PyModel>& given) {
  Model m = given ? *given->model : *(s.builtin ? builtin_model() : load_model(s.study->model_path)).model;
  apply_strength_profile(m, *s.study);
  return {std::make_shared<const Model>(std::move(m))};
}

namespace {

// A solution's maximum hand load (N) as Python sees it: +inf when unbounded.
double hand_load_of(const PostureSolution& s) {
  return s.max_load_unbounded ? std::numeric_limits<double>::infinity() : s.max_load;
}

PyStudy load_study(const std::string& path) { return {std::make_shared<StudyDefinition>(read_study_file(path)), false}; }

PyStudy builtin_study() {
  return {std::make_shared<StudyDefinition>(read_study_string(std::string(builtin_reference_study_toml()), kBuiltinStudyLabel)),
          true};
}

// The seated setup of a study on a model, its cases, and one workspace (not for concurrent use).
class Seated {
 public:
  Seated(const PyStudy& study, const std::optional<PyModel>& model)
      : study_(study),
        model_(model_of(study, model)),
        setup_(make_study_setup(*model_.model, *study.study)),
        ws_(*model_.model) {}

  std::vector<std::string> dof_names() const { return names_of(setup_.dofs); }
  std::vector<std::string> coupled_levels() const { return names_of(setup_.coupled_levels); }

  py::dict evaluate(double pitch_deg, double roll_deg) {
    PostureSolution s;
    evaluate_seated_posture(*model_.model, setup_, pitch_deg * kDeg, roll_deg * kDeg, ws_, s);
    return posture_dict(s);
  }

  py::dict solve(int case_id, double pitch_deg, double roll_deg, bool max_load) {
    const Case& c = case_of(case_id);
    const PostureSolution s = solve_posture(*model_.model, setup_, c, pitch_deg * kDeg, roll_deg * kDeg, ws_,
                                            max_load ? HandLoad::Maximize : HandLoad::Skip);
    py::dict d = posture_dict(s);
    d["case"] = c.id;
    d["feasible"] = s.feasible;
    d["channel_names"] = names_of(c.channels);
    d["excitation"] = s.excitation;
    d["muscle_names"] = names_of(model_.model->muscles);
    d["force"] = s.force;
    d["objective"] = s.feasible ? s.objective : std::numeric_limits<double>::quiet_NaN();
    d["constraint_moment"] = s.constraint_moment;
    d["constraint_passive"] = s.constraint_passive;
    d["coupled_levels"] = coupled_levels();
    d["max_load"] = max_load ? hand_load_of(s) : std::numeric_limits<double>::quiet_NaN();
    std::vector<std::string> saturated, off;
    for (int k : s.at_upper_bound) saturated.push_back(c.channels[static_cast<std::size_t>(k)].name);
    for (int k : s.at_lower_bound) off.push_back(c.channels[static_cast<std::size_t>(k)].name);
    d["saturated_channels"] = saturated;
    d["off_channels"] = off;
    return d;
  }

 private:
  const Case& case_of(int id) {
    for (const Case& c : cases_)
      if (c.id == id) return c;
    cases_.push_back(build_case(*model_.model, *study_.study, find_case(*study_.study, id)));
    return cases_.back();
  }

  py::dict posture_dict(const PostureSolution& s) const {
    return py::dict("pitch_deg"_a = degrees_of(s.trunk_pitch), "roll_deg"_a = degrees_of(s.trunk_roll),
                    "dof_names"_a = dof_names(), "coordinates"_a = as_array(in_interface_units(*model_.model, ws_.pose.kin.q)),
                    "coordinates_rad"_a = as_array(ws_.pose.kin.q), "coordinate_names"_a = names_of(model_.model->coordinates),
                    "muscle_lengths"_a = as_array(ws_.pose.geometry.length), "moment_arms"_a = ws_.pose.geometry.moment_arm,
                    "gravity_moment"_a = s.gravity_moment, "passive_moment"_a = s.passive_moment,
                    "required_moment"_a = s.required_moment);
  }

  PyStudy study_;
  PyModel model_;
  SeatedSetup setup_;
  SeatedWorkspace ws_;
  std::deque<Case> cases_;  // stable references
};

// A study's results: grids as arrays indexed [pitch, roll] (and [channel, pitch, roll]).
struct PyStudyResult {
  std::shared_ptr<const StudyResult> result;
  std::shared_ptr<const Model> model;

  const CaseResult& case_result(int id) const {
    for (const CaseResult& c : result->cases)
      if (c.c.id == id) return c;
    throw InputError(result->study.file + ": case " + std::to_string(id) + " was not run");
  }

  py::dict case_dict(int id) const {
    const CaseResult& cr = case_result(id);
    const auto np = static_cast<py::ssize_t>(result->pitch_deg.size()), nr = static_cast<py::ssize_t>(result->roll_deg.size());
    const auto nc = static_cast<py::ssize_t>(cr.c.channels.size());
    const auto nm = static_cast<py::ssize_t>(model->muscles.size());
    py::array_t<bool> feasible({np, nr});
    py::array_t<double> objective({np, nr}), load({np, nr}), excitation({nc, np, nr}), force({nm, np, nr});
    auto f = feasible.mutable_unchecked<2>();
    auto o = objective.mutable_unchecked<2>();
    auto l = load.mutable_unchecked<2>();
    auto e = excitation.mutable_unchecked<3>();
    auto F = force.mutable_unchecked<3>();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (py::ssize_t i = 0; i < np; ++i)
      for (py::ssize_t j = 0; j < nr; ++j) {
        const PostureSolution& s = cr.grid[static_cast<std::size_t>(i * nr + j)];
        f(i, j) = s.feasible;
        o(i, j) = s.feasible ? s.objective : nan;
        l(i, j) = s.feasible ? hand_load_of(s) : nan;
        for (py::ssize_t k = 0; k < nc; ++k) e(k, i, j) = s.feasible ? s.excitation[k] : nan;
        for (py::ssize_t k = 0; k < nm; ++k) F(k, i, j) = s.feasible ? s.force[k] : nan;
      }
    py::dict summary("feasible_count"_a = cr.feasible_count, "feasible_percent_of_case1"_a = cr.feasible_percent_of_case1,
                     "nominal_feasible"_a = cr.nominal_feasible, "max_flexion_deg"_a = cr.max_flexion_deg,
                     "max_extension_deg"_a = cr.max_extension_deg, "max_lateral_bend_deg"_a = cr.max_lateral_bend_deg,
                     "load_at_nominal"_a = cr.load_at_nominal, "max_load"_a = cr.max_load,
                     "max_load_pitch_deg"_a = cr.max_load_pitch_deg, "max_load_roll_deg"_a = cr.max_load_roll_deg);
    return py::dict("id"_a = cr.c.id, "name"_a = cr.c.name, "channel_names"_a = names_of(cr.c.channels),
                    "muscle_names"_a = names_of(model->muscles), "feasible"_a = feasible, "objective"_a = objective,
                    "max_load"_a = load, "excitation"_a = excitation, "force"_a = force, "summary"_a = summary);
  }
};

// The request run_study makes: the grid alone, every solution kept (what Python reads).
StudyRequest python_request(const std::optional<std::vector<int>>& cases, int threads) {
  StudyRequest request;
  request.case_ids = cases.value_or(std::vector<int>{});
  request.outputs = false;
  request.keep_postures = true;
  request.threads = threads;
  return request;
}

// What run_study will take, before it runs: as the command line's estimate line, with every
// solution of the grid held (Python reads them all).
py::dict estimate(const PyStudy& study, const std::optional<std::vector<int>>& cases, int threads,
                  const std::optional<PyModel>& model) {
  const PyModel m = model_of(study, model);
  const StudyRunPlan plan = plan_study_run(*m.model, *study.study, python_request(cases, threads));
  const StudyResult& h = plan.grid.header;
  const long postures = static_cast<long>(h.pitch_deg.size() * h.roll_deg.size());
  const int team = threads > 0 ? threads : omp_get_max_threads();
  const double seconds = measure_seconds_per_posture(*m.model, plan.grid) * static_cast<double>(postures) / team;
  const double memory = resident_memory_bytes() + estimated_streaming_bytes(*m.model, plan.grid, postures);
  return py::dict("cases"_a = h.cases.size(), "postures"_a = postures, "threads"_a = team, "seconds"_a = seconds,
                  "memory_bytes"_a = memory, "available_memory_bytes"_a = available_memory_bytes());
}

PyStudyResult run(const PyStudy& study, const std::optional<std::vector<int>>& cases, int threads,
                  const std::optional<PyModel>& model, bool force, const std::optional<py::function>& progress) {
  check_threads("run_study", threads);
  if (cases)  // as the command line's --cases: a case twice would be run twice
    for (std::size_t i = 0; i < cases->size(); ++i)
      if (std::find(cases->begin(), cases->begin() + static_cast<std::ptrdiff_t>(i), (*cases)[i]) !=
          cases->begin() + static_cast<std::ptrdiff_t>(i))
        throw InputError("run_study: case " + std::to_string((*cases)[i]) + " is listed twice");
  const PyModel m = model_of(study, model);
  const StudyRequest request = python_request(cases, threads);
  const StudyRunPlan plan = plan_study_run(*m.model, *study.study, request);  // once: the refusal's and the run's
  const StudyResult& h = plan.grid.header;
  // What cannot fit is refused before it starts, as the command line refuses it.
  refuse_unless_it_fits("run_study: study " + study.study->name,
                        estimated_streaming_bytes(*m.model, plan.grid, static_cast<long>(h.pitch_deg.size() * h.roll_deg.size())),
                        force, "shrink the grid or the cases");
  std::shared_ptr<StudyResult> r;
  {
    py::gil_scoped_release release;  // the study runs on its own threads, Python goes on
    r = std::make_shared<StudyResult>(
        run_study_file(*m.model, *study.study, plan, request, {}, progress_callback(progress)).result);
  }
  return {r, m.model};
}

// A recorded motion solved frame by frame (trunkfes track).
struct PyTrackResult {
  std::shared_ptr<const TrackedMotion> tracked;
  std::shared_ptr<const Model> model;

  // The frames as track's .sto holds them (unholdable frames: holdable False, excitations NaN).
  PyTable frames() const {
    const TrackedMotion& t = *tracked;
    PyTable table;
    std::vector<double> pitch, roll, load;
    std::vector<bool> holdable;
    std::vector<std::vector<double>> excitation(t.c.channels.size());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const PostureSolution& s : t.frames) {
      pitch.push_back(degrees_of(s.trunk_pitch));
      roll.push_back(degrees_of(s.trunk_roll));
      holdable.push_back(s.feasible);
      load.push_back(s.feasible ? hand_load_of(s) : nan);
      for (std::size_t k = 0; k < excitation.size(); ++k)
        excitation[k].push_back(s.feasible ? s.excitation[static_cast<Eigen::Index>(k)] : nan);
    }
    table.add_numbers("time", t.time);
    table.add_numbers("pitch_deg", pitch);
    table.add_numbers("roll_deg", roll);
    table.add_flags("holdable", holdable);
    table.add_numbers("max_hand_load_N", load);
    for (std::size_t k = 0; k < excitation.size(); ++k) table.add_numbers("excitation:" + t.c.channels[k].name, excitation[k]);
    return table;
  }

  // OpenSim's controls at the holdable frames: every model muscle's excitation (its channel's).
  PyTable controls() const {
    const TrackedMotion& t = *tracked;
    std::vector<double> time;
    std::vector<std::vector<double>> u(model->muscles.size());
    for (std::size_t f = 0; f < t.frames.size(); ++f) {
      if (!t.frames[f].feasible) continue;
      time.push_back(t.time[f]);
      const std::vector<double> row = muscle_excitations(t.c, t.frames[f], model->muscles.size());
      for (std::size_t k = 0; k < row.size(); ++k) u[k].push_back(row[k]);
    }
    PyTable table;
    table.add_numbers("time", time);
    for (std::size_t k = 0; k < u.size(); ++k) table.add_numbers(model->muscles[k].name, u[k]);
    return table;
  }
};

// The motion's angle unit: its header's inDegrees, or `angles` ("deg"/"rad"), which must agree
// with a header that says.
std::optional<AngleUnit> motion_unit(const StorageTable& table, const std::optional<std::string>& angles,
                                     const std::string& path) {
  if (angles && *angles != "deg" && *angles != "rad")
    throw InputError("track: angles must be 'deg' or 'rad', not '" + *angles + "'");
  std::optional<AngleUnit> given;
  if (angles) given = *angles == "deg" ? AngleUnit::Degrees : AngleUnit::Radians;
  return table_angle_unit(table, given, path, angles ? "angles='" + *angles + "'" : "");
}

PyTrackResult track(const PyStudy& study, const std::string& motion_path, int case_id, const std::string& pitch_column,
                    const std::string& roll_column, const std::optional<std::string>& angles, int threads,
                    const std::optional<PyModel>& model) {
  check_threads("track", threads);
  StorageTable table = read_storage_file(motion_path);
  const std::optional<AngleUnit> unit = motion_unit(table, angles, motion_path);
  find_case(*study.study, case_id);  // an unknown case: InputError naming the study file
  const PyModel m = model_of(study, model);
  const RecordedMotion motion{motion_path, std::move(table.columns), std::move(table.rows), unit};
  py::gil_scoped_release release;
  const StudyPlan plan = plan_study(*m.model, *study.study, {case_id});
  auto t = std::make_shared<const TrackedMotion>(
      track_motion(*m.model, plan, case_id, motion_frames(*m.model, plan, motion, pitch_column, roll_column), threads));
  return {t, m.model};
}

}  // namespace

namespace {
// trunkfes.Study, load_study, builtin_study, Seated.
void bind_study(py::module_& m) {
  py::class_<PyStudy>(m, "Study", "A study file (TOML): the seated setup, the grid, the cases.")
      .def_property_readonly(
          "file", [](const PyStudy& s) { return s.study->file; }, "The study file it was read from.")
      .def_property_readonly(
          "name", [](const PyStudy& s) { return s.study->name; }, "The study's name ([study] name).")
      .def_property_readonly(
          "model_path", [](const PyStudy& s) { return s.study->model_path; },
          "The model file the study names, resolved against the study file's folder.")
      .def_property_readonly(
          "pitch_deg", [](const PyStudy& s) { return as_array(s.study->pitch.values_deg()); },
          "The grid's trunk pitches (deg, flexion positive), ascending.")
      .def_property_readonly(
          "roll_deg", [](const PyStudy& s) { return as_array(s.study->roll.values_deg()); },
          "The grid's trunk rolls (deg, right lateral bend positive), ascending.")
      .def_property_readonly(
          "segments", [](const PyStudy& s) { return s.study->segments; },
          "Segment -> the model muscles it stimulates ({side} already replaced by r and l).")
      .def_property_readonly(
          "cases",
          [](const PyStudy& s) {
            py::list out;
            for (const CaseDefinition& c : s.study->cases)
              out.append(py::dict("id"_a = c.id, "name"_a = c.name, "channels"_a = c.channels));
            return out;
          },
          "The cases as the file lists them: id, name, channels (each a list of segments).")
      .def("__repr__", [](const PyStudy& s) {
        return "<trunkfes.Study '" + s.study->name + "': " + std::to_string(s.study->cases.size()) + " cases>";
      });
  m.def("load_study", &load_study, "path"_a, "Reads a study file (TOML).");
  m.def("builtin_study", &builtin_study, "The built-in reference study (studies/reference.toml) on the built-in model.");

  py::class_<Seated>(m, "Seated",
                     "A study's seated setup on its model, for single postures (one workspace: use one Seated per thread).")
      .def(py::init<const PyStudy&, const std::optional<PyModel>&>(), "study"_a, "model"_a = py::none(),
           "The study's setup on `model`, or on the model the study names (the built-in one for builtin_study()); "
           "the study's strength profile is applied to either.")
      .def_property_readonly("dof_names", &Seated::dof_names,
                             "The equilibrium DOFs, the rows of the moments (the free coordinates the posture moves).")
      .def_property_readonly("coupled_levels", &Seated::coupled_levels,
                             "The coupled lumbar levels, the rows of constraint_moment.")
      .def("evaluate", &Seated::evaluate, "pitch_deg"_a, "roll_deg"_a,
           "Coordinates, muscle lengths, moment arms, and the gravity, passive and required moments about the "
           "equilibrium DOFs (N m) at a trunk posture (deg).")
      .def("solve", &Seated::solve, "case"_a, "pitch_deg"_a, "roll_deg"_a, "max_load"_a = true,
           "One case at one posture: feasible, channel excitations, muscle forces (N), objective, lumbar constraint "
           "moments (N m, levels x 3), maximum hand load (N; inf if unbounded, NaN if not asked).");
}

// trunkfes.StudyResult, TrackResult and the functions that run them.
void bind_runs(py::module_& m) {
  py::class_<PyStudyResult>(m, "StudyResult", "Every case of a study over its grid.")
      .def_property_readonly(
          "pitch_deg", [](const PyStudyResult& r) { return as_array(r.result->pitch_deg); },
          "The grid's trunk pitches (deg), the first index of every grid.")
      .def_property_readonly(
          "roll_deg", [](const PyStudyResult& r) { return as_array(r.result->roll_deg); },
          "The grid's trunk rolls (deg), the second index of every grid.")
      .def_property_readonly(
          "dof_names", [](const PyStudyResult& r) { return r.result->dof_names; }, "The equilibrium DOFs.")
      .def_property_readonly(
          "case_ids",
          [](const PyStudyResult& r) {
            std::vector<int> ids;
            for (const CaseResult& c : r.result->cases) ids.push_back(c.c.id);
            return ids;
          },
          "The ids of the cases run, in the study's order.")
      .def("case", &PyStudyResult::case_dict, "id"_a,
           "One case's grids, indexed [pitch, roll] (excitation [channel, pitch, roll], force [muscle, pitch, roll]; "
           "NaN where infeasible) and its summary.");
  py::class_<PyTrackResult>(m, "TrackResult", "A recorded motion, frame by frame, for one case (trunkfes track).")
      .def_property_readonly(
          "case_id", [](const PyTrackResult& r) { return r.tracked->c.id; }, "The case solved.")
      .def_property_readonly(
          "channel_names", [](const PyTrackResult& r) { return names_of(r.tracked->c.channels); }, "The case's channels.")
      .def_property_readonly("frames", &PyTrackResult::frames,
                             "A row per frame: time (s), pitch_deg, roll_deg, holdable, max_hand_load_N (inf if "
                             "unbounded), excitation:CHANNEL (NaN where not holdable).")
      .def_property_readonly("controls", &PyTrackResult::controls,
                             "OpenSim's controls at the holdable frames: time and every model muscle's excitation.")
      .def_property_readonly(
          "from_coordinates", [](const PyTrackResult& r) { return r.tracked->from_coordinates; },
          "Whether the posture came from the motion's model coordinates (the study's [seated] sums).")
      .def_property_readonly(
          "worst_pelvic_pitch_difference_deg",
          [](const PyTrackResult& r) { return degrees_of(r.tracked->worst_pelvic_pitch_difference); },
          "With from_coordinates: how far the recorded pelvic pitch departs from the study's rhythm (deg); else 0.")
      .def(
          "to_pandas", [](const PyTrackResult& r) { return py::cast(r.frames()).attr("to_pandas")(); },
          "The frames as a pandas.DataFrame.");
  m.def("track", &track, "study"_a, "motion"_a, "case"_a, "pitch_column"_a = "trunk_pitch", "roll_column"_a = "trunk_roll",
        "angles"_a = py::none(), "threads"_a = 0, "model"_a = py::none(),
        "Solves a recorded trunk motion (an OpenSim .sto/.mot file) frame by frame for one case, as trunkfes track. "
        "Its trunk pitch and roll columns (or model coordinates, whose [seated] sums give them) are in degrees when "
        "its header says inDegrees=yes, else radians; angles='deg' or 'rad' says so for a file without that line. "
        "threads 0 (every core) to 256.");

  m.def("estimate_study", &estimate, "study"_a, "cases"_a = py::none(), "threads"_a = 0, "model"_a = py::none(),
        "What run_study will take, before it runs: a dict of cases, postures, threads, seconds (estimated wall time), "
        "memory_bytes (the process's peak, every solution held) and available_memory_bytes (negative when unknown).");
  m.def("run_study", &run, "study"_a, "cases"_a = py::none(), "threads"_a = 0, "model"_a = py::none(), "force"_a = false,
        "progress"_a = py::none(),
        "Runs the listed cases (all by default) over the study's grid; threads 1-256, 0 (the default) every core. The "
        "GIL is released while it runs. A run estimated to need more memory than is available raises InputError "
        "unless force=True (estimate_study says how much). progress(done, total), if given, is called as blocks of "
        "posture solves finish.");
}
}  // namespace

// trunkfes.Study, Seated, StudyResult, TrackResult, and the functions that load and run them.
void bind_seated(py::module_& m) {
  bind_study(m);
  bind_runs(m);
}

}  // namespace trunkfes::python
