#include <trunkfes/geometry/wrapping.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace trunkfes {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Planar core: a taut path from p1 round a circle (centre 0, radius R) to p2.
// Direction s = +1 goes counter-clockwise. theta < 0 means the straight line
// already clears the circle on that side.
struct CircleCandidate {
  int dir = 1;
  double sweep = 0.0;                     // angle swept round the centre from p1 to p2 in direction dir, [0, 2 pi)
  double theta = 0.0;                     // wrap angle on the circle
  double angle1 = 0.0;                    // polar angle of the first tangent point
  double tangent1 = 0.0, tangent2 = 0.0;  // straight tangent lengths
  double mid_angle() const { return angle1 + dir * 0.5 * theta; }
};

// Both directions' candidates (they share the distances and angles, the
// costly part).
struct CirclePair {
  CircleCandidate ccw, cw;
};

CirclePair circle_candidates(double x1, double y1, double x2, double y2, double R) {
  const double d1 = std::hypot(x1, y1), d2 = std::hypot(x2, y2);
  const double a1 = std::acos(std::min(1.0, R / d1)), a2 = std::acos(std::min(1.0, R / d2));
  const double phi1 = std::atan2(y1, x1), phi2 = std::atan2(y2, x2);
  const double tangent1 = std::sqrt(std::max(0.0, d1 * d1 - R * R)), tangent2 = std::sqrt(std::max(0.0, d2 * d2 - R * R));
  CirclePair pair;
  for (int dir : {+1, -1}) {
    double sweep = std::fmod(dir * (phi2 - phi1), kTwoPi);
    if (sweep < 0) sweep += kTwoPi;
    CircleCandidate& c = dir > 0 ? pair.ccw : pair.cw;
    c.dir = dir;
    c.sweep = sweep;
    c.theta = sweep - a1 - a2;
    c.angle1 = phi1 + dir * a1;
    c.tangent1 = tangent1;
    c.tangent2 = tangent2;
  }
  return pair;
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
WrapStatus choose(const CircleCandidate& ccw, const CircleCandidate& cw, bool constrained, bool hits, const SideScore& side,
                  CircleCandidate& chosen) {
  if (!constrained) {
    if (!hits) return WrapStatus::NoWrap;
    if (ccw.theta >= 0 && (cw.theta < 0 || ccw.theta <= cw.theta))
      chosen = ccw;
    else
      chosen = cw;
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
  const auto [ccw, cw] = circle_candidates(a.x(), a.y(), b.x(), b.y(), R);
  auto side = [&](double ang) { return w.quadrant_sign * (w.quadrant_axis == 0 ? std::cos(ang) : std::sin(ang)); };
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

// The discrete part of a ball wrap (sphere, or unit sphere in the scaled
// space of an ellipsoid): status, wrap plane and direction.
struct BallChoice {
  WrapStatus status = WrapStatus::NoWrap;
  Vec3 e1 = Vec3::Zero(), e2 = Vec3::Zero();  // the plane through the centre, q1 and q2
  CircleCandidate c;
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
  wrap_plane(q1, q2, constrained ? w.quadrant_axis : -1, b.e1, b.e2);
  const double x1 = q1.dot(b.e1), y1 = q1.dot(b.e2), x2 = q2.dot(b.e1), y2 = q2.dot(b.e2);
  const auto [ccw, cw] = circle_candidates(x1, y1, x2, y2, R);
  // Scaling by positive semi-axes keeps signs, so the quadrant test can use q.
  auto side = [&](double ang) {
    return constrained ? w.quadrant_sign * (R * (std::cos(ang) * b.e1 + std::sin(ang) * b.e2))[w.quadrant_axis] : 0.0;
  };
  b.status = choose(ccw, cw, constrained, true, side, b.c);
  if (b.status == WrapStatus::Wrapped) b.status = WrapStatus::Mandatory;
  return b;
}

// Sphere of radius R at the origin: great-circle arc in the plane through
// the centre and both end points.
WrapSegmentResult wrap_sphere(const WrapObject& w, const Vec3& p1, const Vec3& p2) {
  WrapSegmentResult r;
  const double R = w.radius;
  const BallChoice b = choose_ball(w, p1, p2, R);
  r.status = b.status;
  if (!r.wraps()) return r;
  const CircleCandidate& c = b.c;
  auto point_at = [&](double ang) -> Vec3 { return R * (std::cos(ang) * b.e1 + std::sin(ang) * b.e2); };
  r.tangent1 = point_at(c.angle1);
  r.tangent2 = point_at(c.angle1 + c.dir * c.theta);
  r.arc_length = R * c.theta;
  return r;
}

// The ellipsoid's shortest path: tangent line, geodesic, tangent line.
//
// Semi-axes d, D = diag(1/d^2); the surface is x'Dx = 1, outward normal n ~ Dx.
// A unit-speed geodesic obeys x' = t, t' = -(t'Dt / |Dx|^2) Dx (all its
// curvature is normal). The path is found by shooting: the first contact
// point T1(phi) runs round p1's circle of tangency (the affine image of the
// unit sphere's), the geodesic leaves it along T1 - p1 and stops where p2
// comes into its tangent plane, and phi is solved so that the last tangent
// points at p2 (1-D Newton; the derivative from the normal Jacobi field,
// J'' + K J = 0, integrated with the geodesic). Newton starts from the normal
// section (normal_section_start) with a coarse shot and finishes with fine ones.
struct GeodesicState {
  Vec3 x, t;     // point and unit tangent
  double J, dJ;  // normal Jacobi field along b = n x t of the phi-variation, and dJ/ds
};

struct Ellipsoid {
  Vec3 D;     // 1 / semi-axes^2
  double k0;  // 1 / (a b c)^2: Gaussian curvature K = k0 / |Dx|^4
  GeodesicState rate(const GeodesicState& s) const {
    const Vec3 Dx = D.cwiseProduct(s.x);
    const double inv_g2 = 1.0 / Dx.squaredNorm();  // one division: the step's latency is in this chain
    return {s.t, -(s.t.cwiseProduct(D).dot(s.t) * inv_g2) * Dx, s.dJ, -k0 * inv_g2 * inv_g2 * s.J};
  }
  // Back onto the surface and its tangent plane after a step (the integrator
  // drifts off both by about 1e-9; projecting cuts the length error about
  // sevenfold). The drift is so small that first-order rescaling is exact to
  // rounding. Returns the next step's length, `turn` radians of normal turning.
  double project(GeodesicState& s, double turn) const {
    s.x *= 1.5 - 0.5 * s.x.cwiseProduct(D).dot(s.x);
    const Vec3 Dx = D.cwiseProduct(s.x);
    const double g2 = Dx.squaredNorm();
    s.t -= (Dx.dot(s.t) / g2) * Dx;
    s.t *= 1.5 - 0.5 * s.t.squaredNorm();
    return step_for(g2, s, turn);
  }
  double step_length(const GeodesicState& s, double turn) const { return step_for(D.cwiseProduct(s.x).squaredNorm(), s, turn); }
  // `turn` radians of normal turning: kappa_n = t'Dt / |Dx|, g2 = |Dx|^2.
  double step_for(double g2, const GeodesicState& s, double turn) const {
    return turn * std::sqrt(g2) / s.t.cwiseProduct(D).dot(s.t);
  }
  // Zero where p2 lies in the tangent plane at x; negative while p2 is hidden.
  double visible(const Vec3& x, const Vec3& p2) const { return D.cwiseProduct(x).dot(p2 - x); }
  double visible_rate(const GeodesicState& s, const Vec3& p2) const {
    return D.cwiseProduct(s.t).dot(p2 - s.x) - D.cwiseProduct(s.x).dot(s.t);
  }
};

GeodesicState axpy(const GeodesicState& s, double h, const GeodesicState& k) {
  return {s.x + h * k.x, s.t + h * k.t, s.J + h * k.J, s.dJ + h * k.dJ};
}

GeodesicState rk4_step(const Ellipsoid& e, const GeodesicState& s, double h) {
  const GeodesicState k1 = e.rate(s);
  const GeodesicState k2 = e.rate(axpy(s, 0.5 * h, k1));
  const GeodesicState k3 = e.rate(axpy(s, 0.5 * h, k2));
  const GeodesicState k4 = e.rate(axpy(s, h, k3));
  const double w = h / 6.0;
  return {s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x), s.t + w * (k1.t + 2 * k2.t + 2 * k3.t + k4.t),
          s.J + w * (k1.J + 2 * k2.J + 2 * k3.J + k4.J), s.dJ + w * (k1.dJ + 2 * k2.dJ + 2 * k3.dJ + k4.dJ)};
}

// Root in [0, 1] of the cubic Hermite interpolant of values v0 < 0 <= v1 and
// slopes m0, m1 (per unit parameter): Newton from the secant, kept in the bracket.
double hermite_root(double v0, double m0, double v1, double m1) {
  double u = v0 / (v0 - v1);
  for (int it = 0; it < 6; ++it) {
    const double u2 = u * u, u3 = u2 * u;
    const double f = (2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * v1 + (u3 - u2) * m1;
    const double df = (6 * u2 - 6 * u) * (v0 - v1) + (3 * u2 - 4 * u + 1) * m0 + (3 * u2 - 2 * u) * m1;
    if (!(df > 0)) break;
    u = std::clamp(u - f / df, 0.0, 1.0);
  }
  return u;
}

// How a shot ended.
enum class ShotEnd { Visible, Missed, TooLong };

// Integrates the geodesic from s with steps of `turn` radians of normal
// turning until p2 comes into view (Visible). When p2 lies close to the
// surface its visible cap is small and a shot can pass beside it: the shot
// then ends where p2 came nearest to view (Missed), which still tells Newton
// which way to turn. TooLong: neither within max_length.
ShotEnd shoot(const Ellipsoid& e, GeodesicState s, const Vec3& p2, double turn, bool refine_end, double max_length,
              GeodesicState& end, double& length) {
  length = 0.0;
  end = s;
  double v = e.visible(s.x, p2);
  if (v >= 0.0) return ShotEnd::Visible;
  double rate = e.visible_rate(s, p2);
  if (rate <= 0.0) return ShotEnd::Missed;
  double h = e.step_length(s, turn);
  while (length < max_length) {
    GeodesicState n = rk4_step(e, s, h);
    const double h_next = e.project(n, turn);
    const double vn = e.visible(n.x, p2), rate_n = e.visible_rate(n, p2);
    if (vn < 0.0 && rate_n > 0.0) {
      s = n;
      v = vn;
      rate = rate_n;
      length += h;
      h = h_next;
      continue;
    }
    // p2 comes into view in this step, or v peaks in it. Past a peak, look
    // before it only: p2's visible cap can be shorter than a step, and the
    // path must leave the surface where p2 first comes into view.
    double span = h;
    GeodesicState far = n;
    double v_far = vn, rate_far = rate_n;
    if (rate_n <= 0.0) {
      span = h * rate / (rate - rate_n);
      far = rk4_step(e, s, span);
      v_far = e.visible(far.x, p2);
      rate_far = std::max(0.0, e.visible_rate(far, p2));
      if (v_far < 0.0) {
        e.project(far, 0.0);
        end = far;
        length += span;
        return ShotEnd::Missed;
      }
    }
    // A cubic through v and its rate at both ends, then one Newton correction
    // kept inside the bracket.
    double tau = span * hermite_root(v, span * rate, v_far, span * rate_far);
    end = rk4_step(e, s, tau);
    const double rate_end = e.visible_rate(end, p2);
    if (refine_end && rate_end > 0.0) {
      const double refined = tau - e.visible(end.x, p2) / rate_end;
      if (refined > 0.0 && refined <= span) {
        tau = refined;
        end = rk4_step(e, s, tau);
      }
    }
    e.project(end, 0.0);
    length += tau;
    return ShotEnd::Visible;
  }
  return ShotEnd::TooLong;
}

// The shooting problem of one wrap: p1's circle of tangency on the unit
// sphere is cos a1 e1 + sin a1 (cos phi m1 + sin phi m2), phi = 0 the affine
// solution's first contact point.
struct EllipsoidShooting {
  Ellipsoid e;
  Vec3 d, p1, p2, e1, m1, m2;
  double ca = 0, sa = 0, max_length = 0;
  int quadrant_axis = -1, quadrant_sign = 0;

  // One shot from phi: the geodesic, the residual g (the last tangent's miss
  // of p2 along b, m) and its derivative dg/dphi from the Jacobi field.
  struct Shot {
    ShotEnd end = ShotEnd::TooLong;
    double phi = 0, g = 0, dg = 0, length = 0;
    Vec3 T1, dT1, t0;
    GeodesicState last;
  };
  Vec3 contact1(double phi) const { return d.cwiseProduct(ca * e1 + sa * (std::cos(phi) * m1 + std::sin(phi) * m2)); }
  Shot shoot_at(double phi, bool fine) const {
    constexpr double kCoarseTurn = 3.0 / 16.0, kFineTurn = 1.0 / 16.0;  // radians of normal turning per step
    Shot r;
    r.phi = phi;
    r.T1 = contact1(phi);
    r.dT1 = d.cwiseProduct(sa * (-std::sin(phi) * m1 + std::cos(phi) * m2));
    const Vec3 lead = r.T1 - p1;
    const double lead_len = lead.norm();
    GeodesicState s;
    s.x = r.T1;
    s.t = r.t0 = lead / lead_len;
    const Vec3 b0 = e.D.cwiseProduct(r.T1).normalized().cross(s.t);
    s.J = r.dT1.dot(b0);
    s.dJ = (r.dT1 - s.t * s.t.dot(r.dT1)).dot(b0) / lead_len;  // the start direction turns with phi
    r.end = shoot(e, s, p2, fine ? kFineTurn : kCoarseTurn, fine, max_length, r.last, r.length);
    const Vec3 tail = p2 - r.last.x;
    const Vec3 b2 = e.D.cwiseProduct(r.last.x).normalized().cross(r.last.t);
    r.g = b2.dot(tail);
    r.dg = -(tail.norm() * r.last.dJ + r.last.J);
    return r;
  }
  // The converged wrap from the last shot and its Newton move dphi, applied
  // to first order (the length is stationary in phi: its error is second order).
  WrapSegmentResult finish(const Shot& s, double dphi) const {
    WrapSegmentResult r;
    r.status = WrapStatus::Mandatory;
    const Vec3 tail = p2 - s.last.x, t2 = s.last.t;
    const Vec3 b2 = e.D.cwiseProduct(s.last.x).normalized().cross(t2);
    const double wt = e.D.cwiseProduct(t2).dot(tail), wb = e.D.cwiseProduct(b2).dot(tail);
    r.tangent1 = contact1(s.phi + dphi);
    r.tangent2 = s.last.x + dphi * s.last.J * (b2 - (wb / wt) * t2);
    r.tangent2 *= 1.5 - 0.5 * r.tangent2.cwiseProduct(e.D).dot(r.tangent2);  // back onto the surface (second order)
    r.arc_length = s.length + dphi * (-s.dT1.dot(s.t0) - s.last.J * wb / wt);
    return r;
  }
  // Newton (coarse shots, then fine) from phi; inside [lo, hi] when given a
  // bracket of a sign change of g, g(lo) < 0 when lo_negative (bisection when
  // Newton leaves it).
  bool solve(double phi, double lo, double hi, bool lo_negative, WrapSegmentResult& out) {
    constexpr double kFineFrom = 4e-2;    // m: coarse shots until Newton moves T1 less than this
    constexpr double kAcceptMove = 5e-5;  // m: a fine Newton move this small is applied to first order
    const bool bracketed = lo < hi;
    bool fine = false;
    for (int it = 0; it < 40; ++it) {
      const Shot s = shoot_at(phi, fine);
      if (s.end == ShotEnd::TooLong) return false;
      if (s.end == ShotEnd::Visible && std::abs(s.g) < std::abs(nearest.g)) nearest = s;
      if (bracketed && !fine) ((s.g < 0) == lo_negative ? lo : hi) = phi;
      double dphi = std::clamp(-s.g / s.dg, -0.5, 0.5);
      if (!std::isfinite(dphi)) dphi = 0.5;
      const double move = std::abs(dphi) * s.dT1.norm();
      // p2 must lie ahead of the last contact point, not behind it.
      const bool ahead = s.last.t.dot(p2 - s.last.x) > 0.0;
      if (fine && s.end == ShotEnd::Visible && ahead && move < kAcceptMove) {
        // The family's length L(phi) has L' ~ -J g / |p2 - T2|, so at the root
        // L'' ~ -J dg / |p2 - T2|: a path with J dg > 0 is a longest one in
        // phi, not a shortest.
        if (s.last.J * s.dg >= 0.0) return false;
        out = finish(s, dphi);
        return true;
      }
      fine = s.end == ShotEnd::Visible && move < kFineFrom;
      phi += dphi;
      if (bracketed && !(phi > lo && phi < hi)) {
        phi = 0.5 * (lo + hi);
        fine = false;
      }
    }
    return false;
  }
  Shot nearest = [] {  // the visible shot of smallest |g| so far
    Shot s;
    s.g = std::numeric_limits<double>::infinity();
    return s;
  }();
  // How far the arc lies on the quadrant's side (its contact points' mean).
  double side(const WrapSegmentResult& r) const {
    return quadrant_sign == 0 || quadrant_axis < 0 ? 0.0 : quadrant_sign * (r.tangent1 + r.tangent2)[quadrant_axis];
  }
};

// A start better than the affine solution (phi = 0), whose arc is a plane
// section through the centre: a geodesic's osculating plane holds the surface
// normal, so take the plane through p1 and p2 that holds the normal at the
// affine arc's midpoint, and start where it cuts p1's circle of tangency
// (the cut nearer phi = 0). Falls back to 0 when the plane misses the circle.
double normal_section_start(const EllipsoidShooting& P, const BallChoice& b) {
  const double mid = b.c.angle1 + b.c.dir * 0.5 * b.c.theta;
  const Vec3 m = P.d.cwiseProduct(std::cos(mid) * b.e1 + std::sin(mid) * b.e2);
  const Vec3 N = (P.p2 - P.p1).cross(P.e.D.cwiseProduct(m));
  // In the scaled space the plane is N'.u = N'.q1 with N' = N o d.
  const Vec3 Ns = N.cwiseProduct(P.d);
  const double rhs = Ns.dot(P.p1.cwiseQuotient(P.d)) - P.ca * Ns.dot(P.e1);
  const double A = P.sa * Ns.dot(P.m1), B = P.sa * Ns.dot(P.m2), R = std::hypot(A, B);
  if (!(R > 0.0) || std::abs(rhs) > R) return 0.0;
  const double base = std::atan2(B, A), half = std::acos(rhs / R);
  auto wrap = [](double a) { return std::remainder(a, kTwoPi); };
  const double c1 = wrap(base + half), c2 = wrap(base - half);
  return std::abs(c1) < std::abs(c2) ? c1 : c2;
}

// Every geodesic path round p1's circle of tangency: coarse shots at 24
// starts, Newton in each bracket of a sign change; the shortest on the
// quadrant's side (the shortest of all when none is). For the rare wraps
// whose Newton from the affine start fails or lands on the other side.
bool scan_ellipsoid(EllipsoidShooting& P, WrapSegmentResult& out) {
  constexpr int kStarts = 24;
  std::array<EllipsoidShooting::Shot, kStarts> shots;
  for (int k = 0; k < kStarts; ++k) shots[k] = P.shoot_at(kTwoPi * k / kStarts, false);
  bool found = false, found_on_side = false;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kStarts; ++k) {
    const auto& a = shots[k];
    const auto& b = shots[(k + 1) % kStarts];
    if (a.end == ShotEnd::TooLong || b.end == ShotEnd::TooLong || (a.g < 0) == (b.g < 0)) continue;
    const double lo = a.phi, hi = k + 1 < kStarts ? b.phi : kTwoPi;
    WrapSegmentResult r;
    if (!P.solve(std::abs(a.g) < std::abs(b.g) ? lo : hi, lo, hi, a.g < 0, r)) continue;
    const double len = (r.tangent1 - P.p1).norm() + r.arc_length + (P.p2 - r.tangent2).norm();
    const bool on_side = P.side(r) >= 0.0;
    if (found_on_side && !on_side) continue;
    if ((on_side && !found_on_side) || len < best) {
      best = len;
      out = r;
      found = true;
      found_on_side = on_side;
    }
  }
  return found;
}

WrapSegmentResult wrap_ellipsoid(const WrapObject& w, const Vec3& p1, const Vec3& p2) {
  const Vec3& d = w.dimensions;
  const BallChoice b = choose_ball(w, p1.cwiseQuotient(d), p2.cwiseQuotient(d), 1.0);
  WrapSegmentResult r;
  r.status = b.status;
  if (!r.wraps()) return r;
  EllipsoidShooting P;
  P.e.D = d.cwiseProduct(d).cwiseInverse();
  P.e.k0 = P.e.D.prod();
  P.d = d;
  P.p1 = p1;
  P.p2 = p2;
  P.e1 = b.e1;
  P.m1 = double(b.c.dir) * b.e2;
  P.m2 = P.e1.cross(P.m1);
  const double a1 = std::acos(1.0 / p1.cwiseQuotient(d).norm());
  P.ca = std::cos(a1);
  P.sa = std::sin(a1);
  P.max_length = kTwoPi * d.maxCoeff();
  P.quadrant_axis = w.quadrant_axis;
  P.quadrant_sign = w.quadrant_sign;
  if (P.solve(normal_section_start(P, b), 0.0, 0.0, true, r) && P.side(r) >= 0.0) return r;
  if (scan_ellipsoid(P, r)) return r;
  // No shortest path found (not seen on the reference models): the shot
  // that came nearest, said so.
  if (!std::isfinite(P.nearest.g)) {
    r = {};
    r.status = WrapStatus::NoWrap;
  } else {
    r = P.finish(P.nearest, 0.0);
  }
  r.converged = false;
  return r;
}

}  // namespace

WrapSegmentResult wrap_segment(const WrapObject& w, const Vec3& p1, const Vec3& p2) {
  switch (w.shape) {
    case WrapShape::Cylinder:
      return wrap_cylinder(w, p1, p2);
    case WrapShape::Sphere:
      return wrap_sphere(w, p1, p2);
    case WrapShape::Ellipsoid:
      return wrap_ellipsoid(w, p1, p2);
  }
  return {};
}

}  // namespace trunkfes
