// Output files are written under a temporary name and renamed into place, so
// a failed or interrupted run never leaves a half-written result.
#pragma once
#include <filesystem>
#include <string>

namespace trunkfes {

// Creates the parent folder if needed; throws OutputError naming the
// path when it cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

// Checks before any work that `path` can be written as a file (its folder
// created and writable, the path not a folder); throws naming it.
void check_output_file(const std::filesystem::path& path);

// Formats a double as the shortest decimal that reads back to it (round-trip exact, 17
// significant digits at most, locale independent, identical on every run); zero as "0", never
// "-0"; NaN as "nan" (CSV writers leave the cell empty instead: format_cell).
std::string format_number(double v);
// A table cell: a missing value (NaN: an unheld posture's excitations, say) is empty; any other
// is format_number's.
std::string format_cell(double v);

}  // namespace trunkfes
