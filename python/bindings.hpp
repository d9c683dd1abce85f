// What the Python module's bindings share (one bind_*.cpp per layer, as Pinocchio's are): the
// model and study handles Python holds, and the helpers that hand numbers over as numpy arrays.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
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

// A grid of values indexed [pitch, roll] from one per grid posture (pitch-major, as every grid).
template <class T>
py::array_t<T> as_grid(const std::vector<T>& per_posture, std::size_t pitches, std::size_t rolls) {
  py::array_t<T> out({static_cast<py::ssize_t>(pitches), static_cast<py::ssize_t>(rolls)});
  std::copy(per_posture.begin(), per_posture.end(), out.mutable_data());
  return out;
}
py::array_t<bool> as_bool_grid(const std::vector<unsigned char>& per_posture, std::size_t pitches, std::size_t rolls);

// A table of named columns of one length (numpy arrays, or lists of strings), as the command
// line's CSV files hold it: a row per item, the files' column names. trunkfes.Table.
struct PyTable {
  std::vector<std::string> names;
  std::vector<py::object> columns;
  py::ssize_t rows = -1;
  void add(const std::string& name, py::object column);
  void add_numbers(const std::string& name, const std::vector<double>& v) { add(name, as_array(v)); }
  void add_counts(const std::string& name, const std::vector<long>& v);
  void add_flags(const std::string& name, const std::vector<bool>& v);
  void add_text(const std::string& name, const std::vector<std::string>& v) { add(name, py::cast(v)); }
};

// Refuses a run whose estimated peak memory (the process's now plus `run_bytes`) exceeds what is
// available, unless `force`: InputError naming `what` and saying how to make it smaller.
void refuse_unless_it_fits(const std::string& what, double run_bytes, bool force, const std::string& smaller);
// The study's model: the one given, else the built-in one for the built-in study, else its file;
// the study's strength profile applied.
PyModel model_of(const PyStudy& s, const std::optional<PyModel>& given);
// A progress(done, total) callback as the C++ stages call it (from the thread that runs them,
// with the GIL released): none when `progress` is None.
std::function<void(long, long)> progress_callback(const std::optional<py::function>& progress);
// The threads argument as the command line's --threads: 0 (every core) to 256.
void check_threads(const std::string& function, int threads);

// Coordinates at this interface: an angle (every coordinate but a translation, as `trunkfes
// inspect` shows them) in degrees, a translation in m. in_interface_units converts a model vector
// (rad or m, dim nq) to them; in_model_units back.
bool is_angle(const Coordinate& c);
std::vector<double> in_interface_units(const Model& model, std::vector<double> q);
std::vector<double> in_model_units(const Model& model, std::vector<double> q);

void bind_errors(py::module_& m);    // trunkfes.Error and its subclasses, from the C++ hierarchy
void bind_model(py::module_& m);     // engine and io: trunkfes.Model, load_model, builtin_model
void bind_storage(py::module_& m);   // io: read_storage
void bind_table(py::module_& m);     // trunkfes.Table
void bind_seated(py::module_& m);    // seated: Study, Seated, StudyResult, run_study, track
void bind_analysis(py::module_& m);  // analysis: select, robustness
void bind_dynamics(py::module_& m);  // controller and dynamics: export_controller, simulate

}  // namespace trunkfes::python
