#include "geometry/wrapping.hpp"

#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace trunkfes {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// Planar core: a taut path from p1 round a circle (centre 0, radius R) to p2.
// Direction s = +1 goes counter-clockwise. theta < 0 means the straight line
// already clears the circle on that side.
struct CircleCandidate {
  int dir = 1;
  double sweep = 0.0;   // angle swept round the centre from p1 to p2 in direction dir, [0, 2 pi)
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
  c.sweep = sweep;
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

// Length of the arc t -> to_real (cos t e1 + sin t e2) (unit circle in the
// scaled space) from angle1, going dir, over theta: composite 4-point
// Gauss-Legendre on 8 panels, cos/sin by angle addition from a few trig calls.
// Templated so the ellipsoid's length can be differentiated automatically.
template <class T>
T mapped_arc_length(const Vec3& scale, const Eigen::Matrix<T, 3, 1>& e1, const Eigen::Matrix<T, 3, 1>& e2, const T& angle1,
                    int dir, const T& theta) {
  using std::cos;
  using std::sin;
  static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  constexpr int panels = 8;
  const T h = theta / double(panels);
  T co[4], so[4];
  for (int g = 0; g < 4; ++g) {
    co[g] = cos(double(dir) * h * (0.5 * (1.0 + gx[g])));
    so[g] = sin(double(dir) * h * (0.5 * (1.0 + gx[g])));
  }
  const T ch = cos(double(dir) * h), sh = sin(double(dir) * h);
  T cb = cos(angle1), sb = sin(angle1);
  const Eigen::Matrix<T, 3, 1> u = scale.cast<T>().cwiseProduct(e1), v = scale.cast<T>().cwiseProduct(e2);
  T len = T(0.0);
  for (int p = 0; p < panels; ++p) {
    for (int g = 0; g < 4; ++g) {
      const T ct = cb * co[g] - sb * so[g], st = sb * co[g] + cb * so[g];
      len += (0.5 * gw[g]) * h * (v * ct - u * st).norm();
    }
    const T cn = cb * ch - sb * sh;
    sb = sb * ch + cb * sh;
    cb = cn;
  }
  return len;
}

// The discrete part of a ball wrap (sphere, or unit sphere in the scaled
// space of an ellipsoid): status, wrap plane and direction.
struct BallChoice {
  WrapStatus status = WrapStatus::NoWrap;
  Vec3 e1 = Vec3::Zero(), e2 = Vec3::Zero();  // the plane through the centre, q1 and q2
  CircleCandidate c;
  bool degenerate_plane = false;  // q1, q2 and the centre in a line
};

BallChoice choose_ball(const WrapObject& w, const Vec3& q1, const Vec3& q2, double R) {
  BallChoice b;
  if (q1.squaredNorm() < R * R || q2.squaredNorm() < R * R) {
    b.status = WrapStatus::InsideRadius;
    return b;
  }
  // Spheres and ellipsoids wrap only a segment that passes through them (as
  // OpenSim's WrapEllipsoid); the quadrant only picks the side to go round.
  if (!segment_hits_ball(q1, q2, R)) return b;
  const bool constrained = w.quadrant_sign != 0 && w.quadrant_axis >= 0;
  b.degenerate_plane = q1.cross(q2).norm() < 1e-12 * q1.norm() * q2.norm();
  wrap_plane(q1, q2, constrained ? w.quadrant_axis : -1, b.e1, b.e2);
  const double x1 = q1.dot(b.e1), y1 = q1.dot(b.e2), x2 = q2.dot(b.e1), y2 = q2.dot(b.e2);
  const auto ccw = circle_candidate(x1, y1, x2, y2, R, +1);
  const auto cw = circle_candidate(x1, y1, x2, y2, R, -1);
  // Scaling by positive semi-axes keeps signs, so the quadrant test can use q.
  auto side = [&](double ang) {
    return constrained ? w.quadrant_sign * (R * (std::cos(ang) * b.e1 + std::sin(ang) * b.e2))[w.quadrant_axis] : 0.0;
  };
  b.status = choose(ccw, cw, constrained, true, side, b.c);
  if (b.status == WrapStatus::Wrapped) b.status = WrapStatus::Mandatory;
  return b;
}

// Sphere of radius R in (possibly scaled) coordinates. `to_real` maps a point
// of that space back to the wrap frame (identity for a true sphere).
WrapSegmentResult wrap_ball(const WrapObject& w, const Vec3& q1, const Vec3& q2, double R,
                            const Eigen::DiagonalMatrix<double, 3>& to_real, bool geodesic) {
  WrapSegmentResult r;
  r.geodesic = geodesic;
  const BallChoice b = choose_ball(w, q1, q2, R);
  r.status = b.status;
  if (!r.wraps()) return r;
  const CircleCandidate& c = b.c;
  auto point_at = [&](double ang) -> Vec3 { return R * (std::cos(ang) * b.e1 + std::sin(ang) * b.e2); };
  r.tangent1 = to_real * point_at(c.angle1);
  r.tangent2 = to_real * point_at(c.angle1 + c.dir * c.theta);
  r.arc_length = geodesic ? R * c.theta : mapped_arc_length<double>(to_real.diagonal(), b.e1, b.e2, c.angle1, c.dir, c.theta);
  return r;
}

}  // namespace

EllipsoidGradient ellipsoid_length_gradient(const WrapObject& w, const Vec3& p1, const Vec3& p2, Vec3& g1, Vec3& g2) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  using V = Eigen::Matrix<AD, 3, 1>;
  const Vec3& d = w.dimensions;
  const BallChoice b = choose_ball(w, p1.cwiseQuotient(d), p2.cwiseQuotient(d), 1.0);
  if (b.status != WrapStatus::Mandatory) return EllipsoidGradient::NoWrap;
  if (b.degenerate_plane) return EllipsoidGradient::Degenerate;
  // The same construction as wrap_ball, with the discrete choices frozen, in
  // forward-mode automatic differentiation with respect to (p1, p2).
  V P1, P2;
  for (int i = 0; i < 3; ++i) {
    P1[i] = AD(p1[i], 6, i);
    P2[i] = AD(p2[i], 6, 3 + i);
  }
  const V q1 = P1.cwiseQuotient(d.cast<AD>()), q2 = P2.cwiseQuotient(d.cast<AD>());
  const AD r1 = q1.norm(), r2 = q2.norm();
  const V e1 = q1 / r1;
  const V n = q1.cross(q2);
  const V e2 = (n / n.norm()).cross(e1);
  const AD phi2 = atan2(q2.dot(e2), q2.dot(e1));  // phi1 = 0: q1 lies along e1
  const int dir = b.c.dir;
  const double shift = b.c.sweep - dir * std::atan2(p2.cwiseQuotient(d).dot(b.e2), p2.cwiseQuotient(d).dot(b.e1));
  const AD a1 = acos(AD(1.0) / r1), a2 = acos(AD(1.0) / r2);
  const AD theta = AD(double(dir)) * phi2 + AD(shift) - a1 - a2;
  const AD ang1 = AD(double(dir)) * a1, ang2 = ang1 + AD(double(dir)) * theta;
  const V t1 = d.cast<AD>().cwiseProduct(e1 * cos(ang1) + e2 * sin(ang1));
  const V t2 = d.cast<AD>().cwiseProduct(e1 * cos(ang2) + e2 * sin(ang2));
  const AD length = (P1 - t1).norm() + mapped_arc_length<AD>(d, e1, e2, ang1, dir, theta) + (P2 - t2).norm();
  g1 = length.derivatives().head<3>();
  g2 = length.derivatives().tail<3>();
  return EllipsoidGradient::Wrapped;
}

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
