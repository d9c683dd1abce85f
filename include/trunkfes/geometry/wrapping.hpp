// Wrapping of one straight path segment over one wrap object, computed in the
// wrap object's own frame. Our own construction (see docs/engine.md): every
// path is a shortest path, tangent lines plus a geodesic on the surface (a
// helix on a cylinder, a great circle on a sphere, and on an ellipsoid a
// geodesic found by shooting), so moment arms follow from the envelope
// theorem: the contact points ride on the wrap body.
#pragma once
#include <trunkfes/model/model.hpp>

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
  bool beyond_ends = false;  // NoWrap only because both contacts lie past a finite cylinder's ends
  int direction = 0;         // cylinder: +1 counter-clockwise about its z axis, -1 clockwise
  bool converged = true;     // ellipsoid: false if no geodesic was found (the nearest shot is returned)
  bool wraps() const { return status == WrapStatus::Wrapped || status == WrapStatus::Mandatory; }
};

WrapSegmentResult wrap_segment(const WrapObject& w, const Vec3& p1, const Vec3& p2);

}  // namespace trunkfes
