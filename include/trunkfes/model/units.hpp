// Units. Angles are radians inside trunkfes; degrees appear only at the edges (files in degrees,
// the command line, tables), converted with kDeg.
#pragma once
#include <numbers>

namespace trunkfes {

// Radians per degree: angle_rad = angle_deg * kDeg.
inline constexpr double kDeg = std::numbers::pi / 180.0;
// Degrees per radian: angle_deg = angle_rad * kDegPerRad.
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// An angle in degrees for output: the decimal with the fewest significant digits (up to 17) whose
// conversion back, degrees * kDeg, gives `angle_rad` exactly; so an angle read as 7.6085 deg comes
// back as 7.6085, not 7.608499999999999 (angle_rad * kDegPerRad). Non-finite angles pass through.
double degrees_of(double angle_rad);

// The unit a file's or a caller's angles are in.
enum class AngleUnit { Radians, Degrees };

}  // namespace trunkfes
