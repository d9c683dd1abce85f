// Units. Angles are radians inside trunkfes; degrees appear only at the edges (files in degrees,
// the command line, tables), converted with kDeg.
#pragma once
#include <numbers>

namespace trunkfes {

// Radians per degree: angle_rad = angle_deg * kDeg.
inline constexpr double kDeg = std::numbers::pi / 180.0;
// Degrees per radian: angle_deg = angle_rad * kDegPerRad.
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// The unit a file's or a caller's angles are in.
enum class AngleUnit { Radians, Degrees };

}  // namespace trunkfes
