// trunkfes.read_storage: an OpenSim Storage file (.sto/.mot) as a numpy array.
#include <trunkfes/io/storage.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {
namespace {
py::dict read_storage(const std::string& path) {
  const StorageTable t = read_storage_file(path);
  py::array_t<double> data({static_cast<py::ssize_t>(t.rows.size()), static_cast<py::ssize_t>(t.columns.size())});
  auto a = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    for (std::size_t j = 0; j < t.columns.size(); ++j) a(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = t.rows[i][j];
  py::object in_degrees = t.units_declared ? py::object(py::bool_(t.in_degrees)) : py::object(py::none());
  return py::dict("name"_a = t.name, "columns"_a = t.columns, "data"_a = data, "in_degrees"_a = in_degrees);
}

}  // namespace

void bind_storage(py::module_& m) {
  m.def("read_storage", &read_storage, "path"_a,
        "Reads an OpenSim Storage file (.sto/.mot): name, column labels, data (rows x columns), in_degrees (None if "
        "the file does not say).");
}

}  // namespace trunkfes::python
