// OpenSim Storage files (.sto, .mot), read and written. A header ended by
// "endheader" (name line, key=value lines such as version, nRows, nColumns,
// inDegrees; SIMM-era "datarows N" / "datacolumns N" are accepted too), one
// line of column labels, then rows of numbers separated by tabs or spaces.
// Angles are returned as stored; `in_degrees` says which unit they are in.
// Written files are read back by OpenSim 4 and by read_storage_file.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <trunkfes/io/osim_reader.hpp>  // ModelFileError
#include <trunkfes/model/units.hpp>

namespace trunkfes {

struct StorageTable {
  std::string name;                       // first header line
  bool in_degrees = false;                // inDegrees=yes
  bool units_declared = true;             // false: the file has no inDegrees line (the reader sets it)
  std::vector<std::string> columns;       // labels, the first usually "time"
  std::vector<std::vector<double>> rows;  // each of columns.size() values

  // Index of the column labelled `label`, or -1.
  int find_column(const std::string& label) const;
};

// The unit of a table's angles: its header's inDegrees, or `given` (a file with no inDegrees line),
// which must agree with a header that says (InputError naming `path`, the header's value and
// `given_as`, how the caller was told: "--degrees", "angles='deg'"). Empty when neither says.
std::optional<AngleUnit> table_angle_unit(const StorageTable& table, std::optional<AngleUnit> given, const std::string& path,
                                          const std::string& given_as);

// Throws ModelFileError (file:line: what was expected) on any malformed
// header, label line or row: counts that disagree with nRows/nColumns,
// non-numeric or non-finite values, duplicate labels, no rows.
StorageTable read_storage_file(const std::string& path);
StorageTable read_storage_string(const std::string& text, const std::string& label);

// OpenSim Storage text: header (name, version=1, nRows, nColumns, inDegrees, endheader), the
// tab-separated column labels (the first "time"), then `rows` (each of columns.size() values,
// shortest round-trip decimals, NaN as "nan"). `angles` is the unit of the rotational columns.
std::string storage_text(const std::string& name, const std::vector<std::string>& columns,
                         const std::vector<std::vector<double>>& rows, AngleUnit angles);

// The parts of storage_text, for a writer that streams rows: the header and label line for
// `rows` rows, and one row appended to `out`.
std::string storage_header(const std::string& name, const std::vector<std::string>& columns, std::size_t rows, AngleUnit angles);
void append_storage_row(std::string& out, const std::vector<double>& row);

}  // namespace trunkfes
