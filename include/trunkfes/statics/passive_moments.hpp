// Passive joint moment models of the reference study's model, as named configurable models.
// Moments in N m, positive in the direction of the angle's positive sense.
#pragma once
#include <string>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

// Both hips together: T = a1 exp(b1 th_hip + c1 th_knee) - a2 exp(b2 th_hip + c2 th_knee),
// angles in radians, hip and knee flexion positive, T positive flexing.
struct HipPassiveMoment {
  std::string name;
  double a1, b1, c1, a2, b2, c2;
  double moment(double hip_flexion_rad, double knee_flexion_rad) const;
  double d_moment_d_hip(double hip_flexion_rad, double knee_flexion_rad) const;
  // The elastic energy (J, from an arbitrary reference) whose -d/d(hip flexion) is the moment.
  double energy(double hip_flexion_rad, double knee_flexion_rad) const;
};

// The reference study: non-disabled and SCI parameter sets.
HipPassiveMoment hip_passive_non_disabled();
HipPassiveMoment hip_passive_sci();
// By name ("non_disabled" or "sci"); throws InputError otherwise.
HipPassiveMoment hip_passive_by_name(const std::string& name);

// Zero inside a neutral zone |th| <= zone; outside, linear and restoring:
// T = -k (th - zone) for th > zone, -k' (th + zone) for th < -zone.
struct NeutralZoneStiffness {
  double zone_rad = 0.0;
  double stiffness_positive = 0.0;  // N m / rad, for th > zone (e.g. flexion)
  double stiffness_negative = 0.0;  // N m / rad, for th < -zone (e.g. extension)
  double moment(double angle_rad) const;
  double energy(double angle_rad) const;  // J, 0 in the zone: -d/d(angle) of it is the moment
};

// L5-S1: flexion-extension +-3.0 deg, 1.0 (flexion) / 1.28 (extension) N m/deg;
// lateral bend +-1.8 deg, 7.69 N m/deg; axial twist +-0.7 deg, 1.82 N m/deg.
struct LumbosacralPassiveMoment {
  NeutralZoneStiffness flexion, lateral_bend, axial_twist;
};
LumbosacralPassiveMoment lumbosacral_passive_default();

}  // namespace trunkfes
