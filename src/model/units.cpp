#include <trunkfes/model/units.hpp>

#include <charconv>
#include <cmath>

namespace trunkfes {

double degrees_of(double angle_rad) {
  const double approx = angle_rad * kDegPerRad;
  if (!std::isfinite(approx)) return approx;
  char buf[64];
  for (int digits = 1; digits <= 17; ++digits) {
    const auto written = std::to_chars(buf, buf + sizeof buf, approx, std::chars_format::general, digits);
    double candidate = 0.0;
    std::from_chars(buf, written.ptr, candidate);
    if (candidate * kDeg == angle_rad) return candidate + 0.0;  // + 0.0: no negative zero
  }
  return approx + 0.0;
}

}  // namespace trunkfes
