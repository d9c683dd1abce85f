// The scenario file (TOML): a simulation's desired-posture trajectory and disturbances
// (dynamics/scenario.hpp), read and checked key by key, as the study file is.
#pragma once
#include <string>

#include <trunkfes/dynamics/scenario.hpp>

namespace trunkfes {

// Throws StudyFileError naming the file, the line and the key: unknown keys, missing or
// non-finite values, no waypoint, waypoint times that do not increase, a negative pulse, a
// duration that is not positive (at most 3600 s), angles beyond +-90 deg.
Scenario read_scenario_file(const std::string& path);
Scenario read_scenario_string(const std::string& text, const std::string& path);

}  // namespace trunkfes
