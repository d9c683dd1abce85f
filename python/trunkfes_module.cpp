// `import trunkfes`: the library from Python; the bindings are one bind_*.cpp per layer. Glue
// only: every number comes from the C++ stages (read_osim_file, evaluate_pose, evaluate_seated_posture, solve_posture,
// run_study, read_storage_file), handed over as numpy arrays and dicts keyed by the model's and
// study's own names. Angles at this interface are in degrees (as in study files and outputs);
// everything else is SI. C++ errors arrive as trunkfes.Error and its subclasses, with the C++
// message.
#include <cstdio>
#include <stdexcept>

#include <trunkfes/io/machine.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {

void bind_errors(py::module_& m) {
  // The Python classes mirror the C++ hierarchy; one translator maps each C++ class, most derived first.
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<InputError> input(m, "InputError", error.ptr());
  static py::exception<SolverError> solver(m, "SolverError", error.ptr());
  static py::exception<OutputError> output(m, "OutputError", error.ptr());
  error.doc() = "Any trunkfes error; its message is the C++ one.";
  input.doc() = "A file, study, model or argument that cannot be used (the message names it and what was expected).";
  solver.doc() = "A solver that could not answer (the message says which, and at what).";
  output.doc() = "A result that cannot be written (the message names the file or folder).";
  // pybind11's translator type takes the exception_ptr by value.
  py::register_exception_translator([](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input.ptr(), e.what());
    } catch (const SolverError& e) {
      PyErr_SetString(solver.ptr(), e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(output.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const py::cast_error& e) {
      // A value of the wrong type inside a dict or list an argument holds (a name -> value dict
      // with a string value): the caller's to fix, as any other bad input. Its text names the types.
      PyErr_SetString(input.ptr(), (std::string("a value of the wrong type: ") + e.what()).c_str());
    }
  });
}

py::array_t<bool> as_bool_grid(const std::vector<unsigned char>& per_posture, std::size_t pitches, std::size_t rolls) {
  py::array_t<bool> out({static_cast<py::ssize_t>(pitches), static_cast<py::ssize_t>(rolls)});
  bool* d = out.mutable_data();
  for (std::size_t g = 0; g < per_posture.size(); ++g) d[g] = per_posture[g] != 0;
  return out;
}

void PyTable::add(const std::string& name, py::object column) {
  const auto n = static_cast<py::ssize_t>(py::len(column));
  if (rows >= 0 && n != rows)  // a binding's mistake, not the user's
    throw std::logic_error("table column " + name + " has " + std::to_string(n) + " rows, not " + std::to_string(rows));
  rows = n;
  names.push_back(name);
  columns.push_back(std::move(column));
}

void PyTable::add_counts(const std::string& name, const std::vector<long>& v) {
  py::array_t<long> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  add(name, a);
}

void PyTable::add_flags(const std::string& name, const std::vector<bool>& v) {
  py::array_t<bool> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  add(name, a);
}

void refuse_unless_it_fits(const std::string& what, double run_bytes, bool force, const std::string& smaller) {
  const double need = resident_memory_bytes() + run_bytes, have = available_memory_bytes();
  if (force || have < 0 || need <= have) return;
  char text[160];
  std::snprintf(text, sizeof text, " needs an estimated %.3g GB of memory and %.3g GB is available: ", need / 1e9, have / 1e9);
  throw InputError(what + text + smaller + ", or pass force=True");
}

std::function<void(long, long)> progress_callback(const std::optional<py::function>& progress) {
  if (!progress) return {};
  return [f = *progress](long done, long total) {  // from the thread that runs the stage: take the GIL back
    py::gil_scoped_acquire acquire;
    f(done, total);
  };
}

void check_threads(const std::string& function, int threads) {
  // As the command line's --threads: more threads than that are no use and exhaust the machine.
  if (threads < 0 || threads > 256)
    throw InputError(function + ": threads must be 0 (every core) to 256, not " + std::to_string(threads));
}

namespace {
py::object table_column(const PyTable& t, const std::string& name) {
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (t.names[k] == name) return t.columns[k];
  std::string known;
  for (const auto& n : t.names) known += (known.empty() ? "" : ", ") + n;
  throw py::key_error("no column '" + name + "' (columns: " + known + ")");
}

py::dict table_dict(const PyTable& t) {
  py::dict d;
  for (std::size_t k = 0; k < t.names.size(); ++k) d[py::str(t.names[k])] = t.columns[k];
  return d;
}

py::object table_frame(const PyTable& t) {
  py::module_ pandas;
  try {
    pandas = py::module_::import("pandas");
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ImportError)) throw;
    throw py::import_error("to_pandas needs pandas (Debian: apt install python3-pandas); to_dict() gives the same columns");
  }
  return pandas.attr("DataFrame")(table_dict(t), "columns"_a = t.names);
}
}  // namespace

void bind_table(py::module_& m) {
  py::class_<PyTable>(m, "Table",
                      "Named columns of one length (numpy arrays, or lists of strings): a row per item, named as the "
                      "command line's CSV files name them. table['name'] is a column.")
      .def_property_readonly(
          "names", [](const PyTable& t) { return t.names; }, "The column names, in order.")
      .def(
          "__len__", [](const PyTable& t) { return std::max<py::ssize_t>(t.rows, 0); }, "The number of rows.")
      .def("__getitem__", &table_column, "name"_a, "A column by name (KeyError naming the columns there are).")
      .def(
          "__contains__", [](const PyTable& t, const std::string& n) { return std::ranges::count(t.names, n) > 0; }, "name"_a,
          "Whether the table has that column.")
      .def("to_dict", &table_dict, "The columns as a dict name -> column, in order.")
      .def("to_pandas", &table_frame, "The table as a pandas.DataFrame (ImportError, saying so, without pandas).")
      .def("__repr__", [](const PyTable& t) {
        return "<trunkfes.Table: " + std::to_string(std::max<py::ssize_t>(t.rows, 0)) + " rows x " +
               std::to_string(t.names.size()) + " columns>";
      });
}

}  // namespace trunkfes::python

PYBIND11_MODULE(_trunkfes, m) {
  using namespace trunkfes::python;
  m.doc() = "trunkfes: seated-posture FES design (model, seated statics, static optimization, studies)";
  m.attr("__version__") = TRUNKFES_VERSION;
  bind_errors(m);
  bind_table(m);
  bind_model(m);
  bind_storage(m);
  bind_seated(m);
  bind_analysis(m);
  bind_dynamics(m);
}
