// A scenario's desired posture and disturbances over time (scenario.hpp).
#include <trunkfes/dynamics/scenario.hpp>

#include <cmath>
#include <numbers>

namespace trunkfes {

void Scenario::desired_at(double t, double& pitch, double& roll, double& pitch_rate, double& roll_rate) const {
  pitch_rate = roll_rate = 0.0;
  if (desired.empty()) {
    pitch = roll = 0.0;
    return;
  }
  if (t <= desired.front().time) {
    pitch = desired.front().pitch;
    roll = desired.front().roll;
    return;
  }
  for (std::size_t k = 1; k < desired.size(); ++k) {
    const PostureWaypoint& a = desired[k - 1];
    const PostureWaypoint& b = desired[k];
    if (t >= b.time) continue;
    // Half-cosine between the waypoints: s from 0 to 1 with zero rate at both ends.
    const double span = b.time - a.time;
    const double phase = std::numbers::pi * (t - a.time) / span;
    const double s = 0.5 * (1.0 - std::cos(phase)), ds = 0.5 * std::numbers::pi / span * std::sin(phase);
    pitch = a.pitch + s * (b.pitch - a.pitch);
    roll = a.roll + s * (b.roll - a.roll);
    pitch_rate = ds * (b.pitch - a.pitch);
    roll_rate = ds * (b.roll - a.roll);
    return;
  }
  pitch = desired.back().pitch;
  roll = desired.back().roll;
}

namespace {

Vec3 pulses_at(const std::vector<DisturbancePulse>& pulses, double t) {
  Vec3 v = Vec3::Zero();
  for (const DisturbancePulse& p : pulses)
    if (t >= p.start && t < p.start + p.duration) v += p.value;
  return v;
}

}  // namespace

Vec3 Scenario::seat_acceleration_at(double t) const { return pulses_at(seat_acceleration, t); }
Vec3 Scenario::shoulder_push_at(double t) const { return pulses_at(shoulder_push, t); }

}  // namespace trunkfes
