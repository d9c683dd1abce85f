#include <trunkfes/statics/passive_moments.hpp>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/units.hpp>

#include <cmath>
#include <stdexcept>

namespace trunkfes {
namespace {}

double HipPassiveMoment::moment(double th, double knee) const {
  return a1 * std::exp(b1 * th + c1 * knee) - a2 * std::exp(b2 * th + c2 * knee);
}

double HipPassiveMoment::d_moment_d_hip(double th, double knee) const {
  return a1 * b1 * std::exp(b1 * th + c1 * knee) - a2 * b2 * std::exp(b2 * th + c2 * knee);
}

double HipPassiveMoment::energy(double th, double knee) const {
  return -(a1 / b1 * std::exp(b1 * th + c1 * knee) - a2 / b2 * std::exp(b2 * th + c2 * knee));
}

HipPassiveMoment hip_passive_non_disabled() { return {"non_disabled", 13.0, -0.87, 0.51, 6.3, 1.3, -0.65}; }
HipPassiveMoment hip_passive_sci() { return {"sci", 22.0, -1.4, 0.16, 0.83, 2.9, -1.3}; }

HipPassiveMoment hip_passive_by_name(const std::string& name) {
  if (name == "non_disabled") return hip_passive_non_disabled();
  if (name == "sci") return hip_passive_sci();
  throw InputError("unknown hip passive moment model '" + name + "' (expected non_disabled or sci)");
}

double NeutralZoneStiffness::moment(double th) const {
  if (th > zone_rad) return -stiffness_positive * (th - zone_rad);
  if (th < -zone_rad) return -stiffness_negative * (th + zone_rad);
  return 0.0;
}

double NeutralZoneStiffness::energy(double th) const {
  if (th > zone_rad) return 0.5 * stiffness_positive * (th - zone_rad) * (th - zone_rad);
  if (th < -zone_rad) return 0.5 * stiffness_negative * (th + zone_rad) * (th + zone_rad);
  return 0.0;
}

LumbosacralPassiveMoment lumbosacral_passive_default() {
  const double per_deg = 1.0 / kDeg;  // N m/deg -> N m/rad
  return {{3.0 * kDeg, 1.0 * per_deg, 1.28 * per_deg},
          {1.8 * kDeg, 7.69 * per_deg, 7.69 * per_deg},
          {0.7 * kDeg, 1.82 * per_deg, 1.82 * per_deg}};
}

}  // namespace trunkfes
