// trunkfes.Model: an OpenSim model as read, and one pose's lengths, moment arms and gravity.
#include <trunkfes/io/osim_reader.hpp>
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

PyModel load_model(const std::string& path) { return with_pose_warnings(read_osim_file(path)); }

PyModel builtin_model() {
  return with_pose_warnings(read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel));
}

namespace {
// Coordinates from a dict of name -> value (rad or m; others at their defaults, couplers applied)
// or a full vector (dim nq, couplers applied to it).
std::vector<double> coordinates_from(const Model& model, const py::object& q) {
  std::vector<double> out = model.default_coordinates();
  if (py::isinstance<py::dict>(q)) {
    for (const auto& [key, value] : q.cast<py::dict>()) {
      const std::string name = key.cast<std::string>();
      const int k = model.find_coordinate(name);
      if (k < 0) throw InputError(model.source_file + ": no coordinate '" + name + "'");
      out[static_cast<std::size_t>(k)] = value.cast<double>();
    }
  } else if (!q.is_none()) {
    const auto v = q.cast<std::vector<double>>();
    if (v.size() != out.size())
      throw InputError("evaluate: " + std::to_string(v.size()) + " coordinates given, the model has " +
                       std::to_string(out.size()));
    out = v;
  }
  apply_couplers(model, out);
  // As posture: a pose outside the model's ranges (or NaN) is refused, not computed.
  if (const std::string why = coordinate_range_error(model, out); !why.empty()) throw InputError("evaluate: " + why);
  return out;
}

// evaluate_pose at q: lengths, moment arms (joint-level and about the free coordinates), gravity.
py::dict evaluate_model_pose(const PyModel& pm, const py::object& q) {
  const Model& model = *pm.model;
  PoseWorkspace ws = make_pose_workspace(model);
  ws.kin.q = coordinates_from(model, q);
  evaluate_pose(model, ws);
  std::vector<std::string> free_names;
  for (int k : ws.free) free_names.push_back(model.coordinates[static_cast<std::size_t>(k)].name);
  return py::dict("coordinates"_a = as_array(ws.kin.q), "coordinate_names"_a = names_of(model.coordinates),
                  "muscle_names"_a = names_of(model.muscles), "lengths"_a = as_array(ws.geometry.length),
                  "moment_arms"_a = ws.geometry.moment_arm, "free_coordinate_names"_a = free_names,
                  "moment_arms_free"_a = ws.moment_arm_generalized, "gravity_joint_level"_a = ws.gravity_joint_level,
                  "gravity_free"_a = ws.gravity_generalized);
}

}  // namespace

// trunkfes.Model, load_model, builtin_model.
void bind_model(py::module_& m) {
  py::class_<PyModel>(m, "Model", "An OpenSim model as read (read-only).")
      .def_property_readonly("name", [](const PyModel& p) { return p.model->name; })
      .def_property_readonly("source_file", [](const PyModel& p) { return p.model->source_file; })
      .def_property_readonly("bodies", [](const PyModel& p) { return names_of(p.model->bodies); })
      .def_property_readonly("coordinates", [](const PyModel& p) { return names_of(p.model->coordinates); })
      .def_property_readonly("free_coordinates",
                             [](const PyModel& p) {
                               std::vector<std::string> out;
                               for (int k : p.model->free_coordinates())
                                 out.push_back(p.model->coordinates[static_cast<std::size_t>(k)].name);
                               return out;
                             })
      .def_property_readonly("muscles", [](const PyModel& p) { return names_of(p.model->muscles); })
      .def_property_readonly("warnings", [](const PyModel& p) { return p.model->warnings; })
      .def_property_readonly("total_mass", [](const PyModel& p) { return p.model->total_mass(); })
      .def_property_readonly("default_coordinates", [](const PyModel& p) { return as_array(p.model->default_coordinates()); })
      .def_property_readonly("coordinate_ranges",
                             [](const PyModel& p) {
                               py::dict d;
                               for (const Coordinate& c : p.model->coordinates)
                                 d[py::str(c.name)] = py::make_tuple(c.range_min, c.range_max);
                               return d;
                             })
      .def_property_readonly("muscle_parameters",
                             [](const PyModel& p) {
                               py::dict d;
                               for (const Muscle& mu : p.model->muscles)
                                 d[py::str(mu.name)] =
                                     py::dict("type"_a = mu.type, "max_isometric_force"_a = mu.max_isometric_force,
                                              "optimal_fiber_length"_a = mu.optimal_fiber_length,
                                              "tendon_slack_length"_a = mu.tendon_slack_length,
                                              "pennation_angle_at_optimal"_a = mu.pennation_angle_at_optimal);
                               return d;
                             })
      .def("evaluate", &evaluate_model_pose, "q"_a = py::none(),
           "Lengths (m), moment arms (m, muscles x coordinates, joint-level; and about the free coordinates) and "
           "gravity's generalized forces at coordinates q: a dict name -> value (rad or m) or a full vector.")
      .def("__repr__", [](const PyModel& p) {
        return "<trunkfes.Model '" + p.model->name + "': " + std::to_string(p.model->muscles.size()) + " muscles, " +
               std::to_string(p.model->coordinates.size()) + " coordinates>";
      });
  m.def("load_model", &load_model, "path"_a, "Reads an OpenSim .osim model file.");
  m.def("builtin_model", &builtin_model, "The built-in seated trunk-hip model (models/seated_trunk_hip.osim).");
}

}  // namespace trunkfes::python
