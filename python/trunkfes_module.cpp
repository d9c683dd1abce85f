// `import trunkfes`: the library from Python; the bindings are one bind_*.cpp per layer. Glue
// only: every number comes from the C++ stages (read_osim_file, evaluate_pose, evaluate_seated_posture, solve_posture,
// run_study, read_storage_file), handed over as numpy arrays and dicts keyed by the model's and
// study's own names. Angles at this interface are in degrees (as in study files and outputs);
// everything else is SI. C++ errors arrive as trunkfes.Error and its subclasses, with the C++
// message.
#include "bindings.hpp"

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

}  // namespace trunkfes::python

PYBIND11_MODULE(_trunkfes, m) {
  using namespace trunkfes::python;
  m.doc() = "trunkfes: seated-posture FES design (model, seated statics, static optimization, studies)";
  m.attr("__version__") = TRUNKFES_VERSION;
  bind_errors(m);
  bind_model(m);
  bind_storage(m);
  bind_seated(m);
}
