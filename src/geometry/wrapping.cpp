#include "geometry/wrapping.hpp"

#include <cmath>

namespace trunkfes {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// Planar core: a taut path from p1 round a circle (centre 0, radius R) to p2.
// Direction s = +1 goes counter-clockwise. theta < 0 means the straight line
// already clears the circle on that side.
struct CircleCandidate {
  int dir = 1;
  double theta = 0.0;   // wrap angle on the circle
  double angle1 = 0.0;  // polar angle of the first tangent point
  double tangent1 = 0.0, tangent2 = 0.0;  // straight tangent lengths
  double mid_angle() const { return angle1 + dir * 0.5 * theta; }
};

CircleCandidate circle_candidate(double x1, double y1, double x2, double y2, double R, int dir) {
  const double d1 = std::hypot(x1, y1), d2 = std::hypot(x2, y2);
  const double a1 = std::acos(std::min(1.0, R / d1)), a2 = std::acos(std::min(1.0, R / d2));
  const double phi1 = std::atan2(y1, x1), phi2 = std::atan2(y2, x2);
  double sweep = std::fmod(dir * (phi2 - phi1), kTwoPi);
  if (sweep < 0) sweep += kTwoPi;
  CircleCandidate c;
  c.dir = dir;
  c.theta = sweep - a1 - a2;
  c.angle1 = phi1 + dir * a1;
  c.tangent1 = std::sqrt(std::max(0.0, d1 * d1 - R * R));
  c.tangent2 = std::sqrt(std::max(0.0, d2 * d2 - R * R));
  return c;
}

// Does the segment p1-p2 pass strictly inside a circle/sphere of radius R at 0?
template <class V>
bool segment_hits_ball(const V& p1, const V& p2, double R) {
  const V d = p2 - p1;
  const double dd = d.squaredNorm();
  if (dd <= 0.0) return false;
  const double t = -p1.dot(d) / dd;
  if (!(t > 0.0 && t < 1.0)) return false;
  return (p1 + t * d).squaredNorm() < R * R;
}

// Chooses the wrap direction and the status. `side` scores a polar angle on
// the circle for a quadrant constraint (larger = more on the active side).
template <class SideScore>
WrapStatus choose(const CircleCandidate& ccw, const CircleCandidate& cw, bool constrained, bool hits,
                  const SideScore& side, CircleCandidate& chosen) {
  if (!constrained) {
    if (!hits) return WrapStatus::NoWrap;
    if (ccw.theta >= 0 && (cw.theta < 0 || ccw.theta <= cw.theta)) chosen = ccw; else chosen = cw;
    return chosen.theta > 0 ? WrapStatus::Mandatory : WrapStatus::NoWrap;
  }
  chosen = side(ccw.mid_angle()) >= side(cw.mid_angle()) ? ccw : cw;
  if (!(chosen.theta > 0)) return WrapStatus::NoWrap;
  return hits ? WrapStatus::Mandatory : WrapStatus::Wrapped;
}

WrapSegmentResult wrap_cylinder(const WrapObject& w, const Vec3& p1, const Vec3& p2) {
  WrapSegmentResult r;
  const double R = w.radius;
  const Eigen::Vector2d a(p1.x(), p1.y()), b(p2.x(), p2.y());
  if (a.squaredNorm() < R * R || b.squaredNorm() < R * R) {
    r.status = WrapStatus::InsideRadius;
    return r;
  }
  const bool hits = segment_hits_ball(a, b, R);
  // A quadrant on the cylinder axis (z) cannot choose a side: unconstrained.
  const bool constrained = w.quadrant_sign != 0 && w.quadrant_axis >= 0 && w.quadrant_axis < 2;
  const auto ccw = circle_candidate(a.x(), a.y(), b.x(), b.y(), R, +1);
  const auto cw = circle_candidate(a.x(), a.y(), b.x(), b.y(), R, -1);
  auto side = [&](double ang) {
    return w.quadrant_sign * (w.quadrant_axis == 0 ? std::cos(ang) : std::sin(ang));
  };
  CircleCandidate c;
  r.status = choose(ccw, cw, constrained, hits, side, c);
  if (!r.wraps()) return r;
  // Unrolled onto the plane, the shortest path is straight: the axial
  // coordinate grows linearly with the horizontal path length (a helix).
  const double arc_h = R * c.theta;
  const double H = c.tangent1 + arc_h + c.tangent2;
  const double dz = p2.z() - p1.z();
  const double z1 = p1.z() + dz * c.tangent1 / H;
  const double z2 = p1.z() + dz * (c.tangent1 + arc_h) / H;
  r.direction = c.dir;
  const double ang2 = c.angle1 + c.dir * c.theta;
  r.tangent1 = Vec3(R * std::cos(c.angle1), R * std::sin(c.angle1), z1);
  r.tangent2 = Vec3(R * std::cos(ang2), R * std::sin(ang2), z2);
  r.arc_length = arc_h * std::sqrt(1.0 + (dz / H) * (dz / H));
  // OpenSim: no wrap when both contact points lie beyond the cylinder's ends.
  const double half = 0.5 * w.length;
  if (w.length > 0 && std::abs(z1) > half && std::abs(z2) > half) {
    r.status = WrapStatus::NoWrap;
    r.arc_length = 0.0;
    r.beyond_ends = true;
  }
  return r;
}

// Plane through the centre containing p1 and p2, as an orthonormal pair.
void wrap_plane(const Vec3& p1, const Vec3& p2, int preferred_axis, Vec3& e1, Vec3& e2) {
  e1 = p1.normalized();
  Vec3 n = p1.cross(p2);
  if (n.norm() < 1e-12 * p1.norm() * p2.norm()) {
    // p1, p2 and the centre are collinear: any plane through the line is
    // equally short; pick one containing the constraint axis, else the
    // coordinate axis least aligned with the line (deterministic).
    Vec3 ref = Vec3::Zero();
    if (preferred_axis >= 0 && std::abs(e1[preferred_axis]) < 0.9) {
      ref[preferred_axis] = 1.0;
    } else {
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (std::abs(e1[i]) < std::abs(e1[k])) k = i;
      ref[k] = 1.0;
    }
    n = e1.cross(ref);
  }
  e2 = n.normalized().cross(e1);
}

// Sphere of radius R in (possibly scaled) coordinates. `to_real` maps a point
// of that space back to the wrap frame (identity for a true sphere).
WrapSegmentResult wrap_ball(const WrapObject& w, const Vec3& q1, const Vec3& q2, double R,
                            const Eigen::DiagonalMatrix<double, 3>& to_real, bool geodesic) {
  WrapSegmentResult r;
  r.geodesic = geodesic;
  if (q1.squaredNorm() < R * R || q2.squaredNorm() < R * R) {
    r.status = WrapStatus::InsideRadius;
    return r;
  }
  const bool hits = segment_hits_ball(q1, q2, R);
  const bool constrained = w.quadrant_sign != 0 && w.quadrant_axis >= 0;
  Vec3 e1, e2;
  wrap_plane(q1, q2, constrained ? w.quadrant_axis : -1, e1, e2);
  const double x1 = q1.dot(e1), y1 = q1.dot(e2), x2 = q2.dot(e1), y2 = q2.dot(e2);
  const auto ccw = circle_candidate(x1, y1, x2, y2, R, +1);
  const auto cw = circle_candidate(x1, y1, x2, y2, R, -1);
  auto point_at = [&](double ang) -> Vec3 { return R * (std::cos(ang) * e1 + std::sin(ang) * e2); };
  // Scaling by positive semi-axes keeps signs, so the quadrant test can use q.
  auto side = [&](double ang) { return constrained ? w.quadrant_sign * point_at(ang)[w.quadrant_axis] : 0.0; };
  // Spheres and ellipsoids wrap only a segment that passes through them (as
  // OpenSim's WrapEllipsoid); the quadrant only picks the side to go round.
  if (!hits) return r;
  CircleCandidate c;
  r.status = choose(ccw, cw, constrained, hits, side, c);
  if (!r.wraps()) return r;
  r.status = WrapStatus::Mandatory;
  const double ang2 = c.angle1 + c.dir * c.theta;
  r.tangent1 = to_real * point_at(c.angle1);
  r.tangent2 = to_real * point_at(ang2);
  if (geodesic) {
    r.arc_length = R * c.theta;
  } else {
    // Length of the mapped arc: composite 4-point Gauss-Legendre on 16 panels.
    // Angles t = angle1 + dir (h p + o_g); cos/sin by angle addition from a
    // handful of trig calls (this runs inside the moment-arm differences).
    static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
    static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
    constexpr int panels = 16;
    const double h = c.theta / panels;
    double co[4], so[4];
    for (int g = 0; g < 4; ++g) {
      co[g] = std::cos(c.dir * h * 0.5 * (1.0 + gx[g]));
      so[g] = std::sin(c.dir * h * 0.5 * (1.0 + gx[g]));
    }
    const double ch = std::cos(c.dir * h), sh = std::sin(c.dir * h);
    double cb = std::cos(c.angle1), sb = std::sin(c.angle1);
    const Vec3 u = to_real * (R * e1), v = to_real * (R * e2);  // mapped arc: cos t u + sin t v
    double len = 0.0;
    for (int p = 0; p < panels; ++p) {
      for (int g = 0; g < 4; ++g) {
        const double ct = cb * co[g] - sb * so[g], st = sb * co[g] + cb * so[g];
        len += 0.5 * h * gw[g] * (-st * u + ct * v).norm();
      }
      const double cn = cb * ch - sb * sh;
      sb = sb * ch + cb * sh;
      cb = cn;
    }
    r.arc_length = len;
  }
  return r;
}

}  // namespace

WrapSegmentResult wrap_segment(const WrapObject& w, const Vec3& p1, const Vec3& p2) {
  switch (w.shape) {
    case WrapShape::Cylinder:
      return wrap_cylinder(w, p1, p2);
    case WrapShape::Sphere:
      return wrap_ball(w, p1, p2, w.radius, Eigen::DiagonalMatrix<double, 3>(1.0, 1.0, 1.0), true);
    case WrapShape::Ellipsoid: {
      const Vec3& d = w.dimensions;
      const Vec3 q1 = p1.cwiseQuotient(d), q2 = p2.cwiseQuotient(d);
      return wrap_ball(w, q1, q2, 1.0, Eigen::DiagonalMatrix<double, 3>(d.x(), d.y(), d.z()), false);
    }
  }
  return {};
}

}  // namespace trunkfes
