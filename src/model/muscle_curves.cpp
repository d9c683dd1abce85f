#include <trunkfes/model/muscle_curves.hpp>

#include <cmath>
#include <sstream>

namespace trunkfes {

double ThelenActiveForceLength::value(double l) const { return std::exp(-(l - 1.0) * (l - 1.0) / k_); }

std::string ThelenActiveForceLength::describe() const {
  std::ostringstream s;
  s << "Thelen2003 Gaussian (KshapeActive " << k_ << ")";
  return s.str();
}

double DeGrooteFreglyActiveForceLength::value(double l) const {
  // Constants of the optcntrlmuscle release used by OpenSim (b11 adjusted so fL(1) = 1).
  struct Term {
    double b1, b2, b3, b4;
  };
  static constexpr Term kTerms[3] = {
      {0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465},
      {0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188},
      {0.1, 1.0, 0.353553390593274, 0.0},
  };
  const double x = (l - 1.0) / scale_ + 1.0;
  double f = 0.0;
  for (const Term& t : kTerms) {
    const double w = t.b3 + t.b4 * x;
    f += t.b1 * std::exp(-0.5 * (x - t.b2) * (x - t.b2) / (w * w));
  }
  return f;
}

std::string DeGrooteFreglyActiveForceLength::describe() const {
  std::ostringstream s;
  s << "DeGrooteFregly2016 (width scale " << scale_ << ")";
  return s.str();
}

namespace {

// Control points of one quintic Bezier "corner" joining (x0,y0) with slope
// dydx0 to (x1,y1) with slope dydx1; curviness c in [0,1] pulls the inner
// points towards the intersection of the two tangent lines.
void corner_control_points(double x0, double y0, double dydx0, double x1, double y1, double dydx1, double c,
                           std::array<double, 6>& xs, std::array<double, 6>& ys) {
  double xc;
  if (std::abs(dydx0 - dydx1) > std::sqrt(2.220446049250313e-16))
    xc = (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1);
  else
    xc = 0.5 * (x0 + x1);
  const double yc = (xc - x1) * dydx1 + y1;
  const double x0m = x0 + c * (xc - x0), y0m = y0 + c * (yc - y0);
  const double x1m = x1 + c * (xc - x1), y1m = y1 + c * (yc - y1);
  xs = {x0, x0m, x0m, x1m, x1m, x1};
  ys = {y0, y0m, y0m, y1m, y1m, y1};
}

double bezier5(double u, const std::array<double, 6>& p) {
  const double v = 1.0 - u;
  const double u2 = u * u, v2 = v * v;
  return v2 * v2 * v * p[0] + 5.0 * u * v2 * v2 * p[1] + 10.0 * u2 * v2 * v * p[2] + 10.0 * u2 * u * v2 * p[3] +
         5.0 * u2 * u2 * v * p[4] + u2 * u2 * u * p[5];
}

double bezier5_du(double u, const std::array<double, 6>& p) {
  const double v = 1.0 - u;
  return 5.0 * (v * v * v * v * (p[1] - p[0]) + 4.0 * u * v * v * v * (p[2] - p[1]) + 6.0 * u * u * v * v * (p[3] - p[2]) +
                4.0 * u * u * u * v * (p[4] - p[3]) + u * u * u * u * (p[5] - p[4]));
}

}  // namespace

MillardActiveForceLength::MillardActiveForceLength(const MillardActiveForceLengthParameters& p) : p_(p) {
  // Knots as in OpenSim's SmoothSegmentedFunctionFactory (Millard 2013), curviness 1.
  const double x0 = p.min_norm_active_fiber_length, x1 = p.transition_norm_fiber_length, x2 = 1.0,
               x3 = p.max_norm_active_fiber_length;
  const double ylow = p.minimum_value, dydx = p.shallow_ascending_slope;
  const double c = 0.1 + 0.8 * 1.0;
  const double xDelta = 0.05 * x2;
  const double xs = x2 - xDelta;
  const double y0 = 0.0;
  const double y1 = 1.0 - dydx * (xs - x1);
  const double dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
  const double x01 = x0 + 0.5 * (x1 - x0), y01 = y0 + 0.5 * (y1 - y0);
  const double x1s = x1 + 0.5 * (xs - x1), y1s = y1 + 0.5 * (1.0 - y1);
  const double y2 = 1.0, y3 = 0.0;
  const double x23 = (x2 + xDelta) + 0.5 * (x3 - (x2 + xDelta)), y23 = y2 + 0.5 * (y3 - y2);
  const double dydx23 = (y3 - y2) / ((x3 - xDelta) - (x2 + xDelta));
  struct Knot {
    double x, y, s;
  };
  const Knot knots[6] = {{x0, ylow, 0.0}, {x01, y01, dydx01}, {x1s, y1s, dydx},
                         {x2, y2, 0.0},   {x23, y23, dydx23}, {x3, ylow, 0.0}};
  for (int i = 0; i < 5; ++i) {
    Segment s;
    corner_control_points(knots[i].x, knots[i].y, knots[i].s, knots[i + 1].x, knots[i + 1].y, knots[i + 1].s, c, s.x, s.y);
    segments_.push_back(s);
  }
}

double MillardActiveForceLength::value(double l) const {
  if (!(l > segments_.front().x[0]) || !(l < segments_.back().x[5])) return p_.minimum_value;
  for (const Segment& s : segments_) {
    if (l > s.x[5]) continue;
    // x(u) is monotone on each corner: Newton from a bisection-safe start.
    double lo = 0.0, hi = 1.0, u = (l - s.x[0]) / (s.x[5] - s.x[0]);
    for (int it = 0; it < 60; ++it) {
      const double fx = bezier5(u, s.x) - l;
      if (std::abs(fx) < 1e-15) break;
      if (fx > 0)
        hi = u;
      else
        lo = u;
      const double dx = bezier5_du(u, s.x);
      double next = (dx > 0) ? u - fx / dx : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - u) < 1e-16) {
        u = next;
        break;
      }
      u = next;
    }
    return bezier5(u, s.y);
  }
  return p_.minimum_value;
}

std::vector<double> MillardActiveForceLength::joins() const {
  std::vector<double> x;
  for (const Segment& s : segments_) x.push_back(s.x[0]);
  x.push_back(segments_.back().x[5]);
  return x;
}

std::string MillardActiveForceLength::describe() const {
  std::ostringstream s;
  s << "Millard2012 quintic Bezier (" << p_.min_norm_active_fiber_length << ", " << p_.transition_norm_fiber_length << ", 1, "
    << p_.max_norm_active_fiber_length << "; slope " << p_.shallow_ascending_slope << ", min " << p_.minimum_value << ")";
  return s.str();
}

FunctionPtr delp_generic_active_force_length_function() {
  // Delp (1990) generic normalised active force-length curve (SIMM dynamic_params).
  static const FunctionPtr f = std::make_shared<SimmSpline>(
      std::vector<double>{-5, 0, 0.401, 0.402, 0.4035, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.61875, 1.62,
                          1.621, 2.2, 5},
      std::vector<double>{0, 0, 0, 0, 0, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0, 0, 0, 0, 0});
  return f;
}

}  // namespace trunkfes
