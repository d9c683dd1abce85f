// trunkfes.Model: an OpenSim model as read, and one pose's lengths, moment arms and gravity.
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/units.hpp>
#include <trunkfes/posture/posture.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/statics/statics.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {
namespace {

// A model as read, with the warnings about muscles that do nothing at its default pose (as the
// command line gives them).
PyModel with_pose_warnings(Model model) {
  for (std::string& w : default_pose_muscle_warnings(model)) model.warnings.push_back(std::move(w));
  return {std::make_shared<const Model>(std::move(model))};
}

}  // namespace

bool is_angle(const Coordinate& c) { return c.motion_type != MotionType::Translational; }

std::vector<double> in_interface_units(const Model& model, std::vector<double> q) {
  for (std::size_t k = 0; k < q.size(); ++k)
    if (is_angle(model.coordinates[k])) q[k] = degrees_of(q[k]);
  return q;
}

std::vector<double> in_model_units(const Model& model, std::vector<double> q) {
  for (std::size_t k = 0; k < q.size(); ++k)
    if (is_angle(model.coordinates[k])) q[k] *= kDeg;
  return q;
}

PyModel load_model(const std::string& path) { return with_pose_warnings(read_osim_file(path)); }

PyModel builtin_model() {
  return with_pose_warnings(read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel));
}

namespace {
// Coordinates from a dict of name -> value or a full vector (dim nq), the others at their
// defaults, couplers applied; in degrees (angles) and m, or, with `radians`, in rad and m.
std::vector<double> coordinates_from(const Model& model, const py::object& q, bool radians) {
  std::vector<double> out = model.default_coordinates();
  if (py::isinstance<py::dict>(q)) {
    for (const auto& [key, value] : q.cast<py::dict>()) {
      const std::string name = key.cast<std::string>();
      const int k = model.find_coordinate(name);
      if (k < 0) throw InputError(model.source_file + ": no coordinate '" + name + "'");
      const Coordinate& c = model.coordinates[static_cast<std::size_t>(k)];
      out[static_cast<std::size_t>(k)] = value.cast<double>() * (radians || !is_angle(c) ? 1.0 : kDeg);
    }
  } else if (!q.is_none()) {
    const auto v = q.cast<std::vector<double>>();
    if (v.size() != out.size())
      throw InputError("evaluate: " + std::to_string(v.size()) + " coordinates given, the model has " +
                       std::to_string(out.size()));
    out = radians ? v : in_model_units(model, v);
  }
  apply_couplers(model, out);
  // As posture: a pose outside the model's ranges (or NaN) is refused, not computed.
  if (const std::string why = coordinate_range_error(model, out); !why.empty()) throw InputError("evaluate: " + why);
  return out;
}

// evaluate_pose at q (degrees) or q_rad: lengths, moment arms (joint-level and about the free
// coordinates), gravity.
py::dict evaluate_model_pose(const PyModel& pm, const py::object& q, const py::object& q_rad) {
  const Model& model = *pm.model;
  if (!q.is_none() && !q_rad.is_none()) throw InputError("evaluate: give q (degrees) or q_rad, not both");
  PoseWorkspace ws = make_pose_workspace(model);
  ws.kin.q = q_rad.is_none() ? coordinates_from(model, q, false) : coordinates_from(model, q_rad, true);
  evaluate_pose(model, ws);
  std::vector<std::string> free_names;
  for (int k : ws.free) free_names.push_back(model.coordinates[static_cast<std::size_t>(k)].name);
  return py::dict("coordinates"_a = as_array(in_interface_units(model, ws.kin.q)), "coordinates_rad"_a = as_array(ws.kin.q),
                  "coordinate_names"_a = names_of(model.coordinates), "muscle_names"_a = names_of(model.muscles),
                  "lengths"_a = as_array(ws.geometry.length), "moment_arms"_a = ws.geometry.moment_arm,
                  "free_coordinate_names"_a = free_names, "moment_arms_free"_a = ws.moment_arm_generalized,
                  "gravity_joint_level"_a = ws.gravity_joint_level, "gravity_free"_a = ws.gravity_generalized);
}

// Each coordinate's range as (min, max), in degrees (angles) and m, or in rad and m.
py::dict coordinate_ranges(const Model& model, bool radians) {
  py::dict d;
  for (const Coordinate& c : model.coordinates) {
    const bool deg = !radians && is_angle(c);
    d[py::str(c.name)] = py::make_tuple(deg ? degrees_of(c.range_min) : c.range_min, deg ? degrees_of(c.range_max) : c.range_max);
  }
  return d;
}

py::dict muscle_parameters(const Model& model) {
  py::dict d;
  for (const Muscle& mu : model.muscles)
    d[py::str(mu.name)] =
        py::dict("type"_a = mu.type, "max_isometric_force"_a = mu.max_isometric_force,
                 "optimal_fiber_length"_a = mu.optimal_fiber_length, "tendon_slack_length"_a = mu.tendon_slack_length,
                 "pennation_angle_at_optimal_deg"_a = degrees_of(mu.pennation_angle_at_optimal));
  return d;
}

}  // namespace

// trunkfes.Model, load_model, builtin_model.
void bind_model(py::module_& m) {
  py::class_<PyModel>(m, "Model", "An OpenSim model as read (read-only).")
      .def_property_readonly(
          "name", [](const PyModel& p) { return p.model->name; }, "The model's name (its <Model name=...>).")
      .def_property_readonly(
          "source_file", [](const PyModel& p) { return p.model->source_file; }, "The file it was read from.")
      .def_property_readonly(
          "bodies", [](const PyModel& p) { return names_of(p.model->bodies); }, "Body names, ground first.")
      .def_property_readonly(
          "coordinates", [](const PyModel& p) { return names_of(p.model->coordinates); }, "Coordinate names (nq).")
      .def_property_readonly(
          "coordinate_units",
          [](const PyModel& p) {
            std::vector<std::string> units;
            for (const Coordinate& c : p.model->coordinates) units.emplace_back(is_angle(c) ? "deg" : "m");
            return units;
          },
          "Each coordinate's unit at this interface: 'deg' (an angle) or 'm' (a translation).")
      .def_property_readonly(
          "free_coordinates",
          [](const PyModel& p) {
            std::vector<std::string> out;
            for (int k : p.model->free_coordinates()) out.push_back(p.model->coordinates[static_cast<std::size_t>(k)].name);
            return out;
          },
          "The coordinates neither locked nor driven by a coupler.")
      .def_property_readonly(
          "muscles", [](const PyModel& p) { return names_of(p.model->muscles); }, "Muscle names.")
      .def_property_readonly(
          "warnings", [](const PyModel& p) { return p.model->warnings; },
          "What the reader skipped or doubts (elements it does not model, muscles that do nothing).")
      .def_property_readonly(
          "total_mass", [](const PyModel& p) { return p.model->total_mass(); }, "Sum of the bodies' masses (kg).")
      .def_property_readonly(
          "default_coordinates",
          [](const PyModel& p) { return as_array(in_interface_units(*p.model, p.model->default_coordinates())); },
          "The default pose (nq): angles in degrees, translations in m.")
      .def_property_readonly(
          "default_coordinates_rad", [](const PyModel& p) { return as_array(p.model->default_coordinates()); },
          "The default pose (nq): angles in radians, translations in m.")
      .def_property_readonly(
          "coordinate_ranges", [](const PyModel& p) { return coordinate_ranges(*p.model, false); },
          "Coordinate name -> (min, max): angles in degrees, translations in m.")
      .def_property_readonly(
          "coordinate_ranges_rad", [](const PyModel& p) { return coordinate_ranges(*p.model, true); },
          "Coordinate name -> (min, max): angles in radians, translations in m.")
      .def_property_readonly(
          "muscle_parameters", [](const PyModel& p) { return muscle_parameters(*p.model); },
          "Muscle name -> type, max_isometric_force (N), optimal_fiber_length (m), tendon_slack_length (m), "
          "pennation_angle_at_optimal_deg.")
      .def("evaluate", &evaluate_model_pose, "q"_a = py::none(), py::kw_only(), "q_rad"_a = py::none(),
           "One pose: muscle lengths (m), moment arms (m per rad; muscles x coordinates, joint-level, and about the "
           "free coordinates with couplers applied) and gravity's generalized forces (N m). The pose is q, a dict "
           "coordinate name -> value or a full vector (nq), angles in degrees and translations in m; or q_rad, the "
           "same with angles in radians. Coordinates not given keep their defaults; couplers are applied; a pose "
           "outside the coordinates' ranges raises InputError. The result holds the pose both ways (coordinates, "
           "coordinates_rad).")
      .def("__repr__", [](const PyModel& p) {
        return "<trunkfes.Model '" + p.model->name + "': " + std::to_string(p.model->muscles.size()) + " muscles, " +
               std::to_string(p.model->coordinates.size()) + " coordinates>";
      });
  m.def("load_model", &load_model, "path"_a, "Reads an OpenSim .osim model file.");
  m.def("builtin_model", &builtin_model, "The built-in seated trunk-hip model (models/seated_trunk_hip.osim).");
}

}  // namespace trunkfes::python
