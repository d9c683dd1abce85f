// Reader for OpenSim Storage files (.sto, .mot): a header ended by
// "endheader" (name line, key=value lines such as version, nRows, nColumns,
// inDegrees; SIMM-era "datarows N" / "datacolumns N" are accepted too), one
// line of column labels, then rows of numbers separated by tabs or spaces.
// Angles are returned as stored; `in_degrees` says which unit they are in.
#pragma once
#include <string>
#include <vector>

#include "modelfile/osim_reader.hpp"  // ModelFileError

namespace trunkfes {

struct StorageTable {
  std::string name;                      // first header line
  bool in_degrees = false;               // inDegrees=yes
  bool units_declared = true;            // false: the file has no inDegrees line (the reader sets it)
  std::vector<std::string> columns;      // labels, the first usually "time"
  std::vector<std::vector<double>> rows;  // each of columns.size() values

  // Index of the column labelled `label`, or -1.
  int find_column(const std::string& label) const;
};

// Throws ModelFileError (file:line: what was expected) on any malformed
// header, label line or row: counts that disagree with nRows/nColumns,
// non-numeric or non-finite values, duplicate labels, no rows.
StorageTable read_storage_file(const std::string& path);
StorageTable read_storage_string(const std::string& text, const std::string& label);

}  // namespace trunkfes
