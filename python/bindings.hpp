// What the Python module's bindings share (one bind_*.cpp per layer, as Pinocchio's are): the
// model and study handles Python holds, and the helpers that hand numbers over as numpy arrays.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <trunkfes/model/model.hpp>
#include <trunkfes/setup/study_file.hpp>

namespace trunkfes::python {

namespace py = pybind11;

// A model read once and shared (read-only) by everything made from it.
struct PyModel {
  std::shared_ptr<const Model> model;
};

// A study file, with the model it names (read when first needed) or the built-in one.
struct PyStudy {
  std::shared_ptr<const StudyDefinition> study;
  bool builtin = false;
};

PyModel load_model(const std::string& path);
PyModel builtin_model();

inline std::vector<std::string> names_of(const auto& items) {
  std::vector<std::string> out;
  out.reserve(items.size());
  for (const auto& x : items) out.push_back(x.name);
  return out;
}

inline py::array_t<double> as_array(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

// Coordinates at this interface: an angle (every coordinate but a translation, as `trunkfes
// inspect` shows them) in degrees, a translation in m. in_interface_units converts a model vector
// (rad or m, dim nq) to them; in_model_units back.
bool is_angle(const Coordinate& c);
std::vector<double> in_interface_units(const Model& model, std::vector<double> q);
std::vector<double> in_model_units(const Model& model, std::vector<double> q);

void bind_errors(py::module_& m);   // trunkfes.Error and its subclasses, from the C++ hierarchy
void bind_model(py::module_& m);    // engine and io: trunkfes.Model, load_model, builtin_model
void bind_storage(py::module_& m);  // io: read_storage
void bind_seated(py::module_& m);   // seated: Study, Seated, StudyResult, run_study

}  // namespace trunkfes::python
