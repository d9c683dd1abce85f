// The project's own seated trunk-hip model and reference study, compiled into the library
// (cmake/embed_files.cmake), so a binary needs no source tree: what `verify`, `export-model` and
// `bench` use when no file is given. The bytes are models/seated_trunk_hip.osim and
// studies/reference.toml as committed.
#pragma once
#include <string_view>

namespace trunkfes {

std::string_view builtin_seated_model_osim();     // models/seated_trunk_hip.osim
std::string_view builtin_reference_study_toml();  // studies/reference.toml

// The labels they carry in messages and in files written from them.
inline constexpr const char* kBuiltinModelLabel = "the built-in seated trunk-hip model (models/seated_trunk_hip.osim)";
inline constexpr const char* kBuiltinStudyLabel = "the built-in reference study (studies/reference.toml)";

}  // namespace trunkfes
