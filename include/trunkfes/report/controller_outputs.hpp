// The folder of `trunkfes export-controller`: everything a stimulator's firmware needs
// to run one case's excitation maps as a posture controller, and how good the table is.
//   controller.json            self-describing: format, trunkfes version, study and model (file,
//                              FNV-1a 64 of their bytes), case, channels (muscles, recruitment
//                              curve, mirror), grid (deg), and per node (pitch-major) feasible,
//                              region, excitation and pulse width (us); the interpolation error
//   controller_case_NN.h       the same table as C99 constant arrays, read by the runtime
//   trunkfes_controller.h/.c   the C99 runtime (runtime/ of the project), copied
//   interpolation_error.csv    per checked cell centre: exact held, moment residual, error per channel
//   and, with figures, interpolation_error (the largest error over the channels per cell) and
//   moment_residual (the moment the table's excitations leave unbalanced there).
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/controller/controller.hpp>

namespace trunkfes {

// Where the table came from, for its header and JSON.
struct ControllerProvenance {
  std::string study_file, study_text, model_file, model_text;
  bool figures = true;
};

// FNV-1a, 64 bits, of `bytes` as 16 hexadecimal digits: identifies a file's version.
std::string fnv1a64_hex(const std::string& bytes);

// The C header of the table: symbols prefixed trunkfes_case_NN; the arrays are defined where
// TRUNKFES_CASE_NN_DEFINE is defined before including it (in one .c file), declared elsewhere.
std::string controller_c_header(const ControllerExport& x, const ControllerProvenance& p);

void write_controller_outputs(const ControllerExport& x, const ControllerProvenance& p, const std::filesystem::path& dir);

}  // namespace trunkfes
