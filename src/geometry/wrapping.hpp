// Wrapping of one straight path segment over one wrap object, computed in the
// wrap object's own frame. Our own exact construction (see docs/wrapping.md):
// cylinder and sphere paths are true shortest paths (helix / great circle
// plus tangent lines); the ellipsoid path is the affine image of the sphere
// solution (tangent lines exact, arc a plane section: not a geodesic).
#pragma once
#include "model/model.hpp"

namespace trunkfes {

enum class WrapStatus {
  InsideRadius,  // an end point lies inside the object: no wrap (OpenSim's "insideRadius")
  NoWrap,        // the straight segment is a valid path
  Wrapped,       // a constrained (quadrant) object forces the path round its active side
  Mandatory,     // the straight segment passes through the object
};

struct WrapSegmentResult {
  WrapStatus status = WrapStatus::NoWrap;
  Vec3 tangent1 = Vec3::Zero();  // first and last contact points, wrap frame
  Vec3 tangent2 = Vec3::Zero();
  double arc_length = 0.0;   // length on the surface from tangent1 to tangent2
  bool geodesic = true;      // false: the envelope theorem does not hold (ellipsoid)
  bool beyond_ends = false;
  int direction = 0;         // cylinder: +1 counter-clockwise about its z axis, -1 clockwise  // NoWrap only because both contacts lie past a finite cylinder's ends
  bool wraps() const { return status == WrapStatus::Wrapped || status == WrapStatus::Mandatory; }
};

WrapSegmentResult wrap_segment(const WrapObject& w, const Vec3& p1, const Vec3& p2);

// Gradient of an ellipsoid wrap's length L(p1, p2) = |p1 - t1| + arc + |t2 - p2|
// with respect to both end points (wrap frame), exact, by forward-mode
// automatic differentiation of the construction (the contact points move with
// the end points, so the envelope theorem does not apply).
enum class EllipsoidGradient { NoWrap, Wrapped, Degenerate };
EllipsoidGradient ellipsoid_length_gradient(const WrapObject& w, const Vec3& p1, const Vec3& p2, Vec3& g1, Vec3& g2);

}  // namespace trunkfes
