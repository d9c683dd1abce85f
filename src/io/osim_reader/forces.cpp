#include <algorithm>
#include <cmath>
#include <set>

#include <trunkfes/io/osim_reader.hpp>  // ModelFileError
#include <trunkfes/model/error.hpp>

#include "reader.hpp"

namespace trunkfes {
namespace {

const std::set<std::string> kIdleForces = {
    // Actuators produce no force without a control; contact needs contact.
    "CoordinateActuator",
    "PointActuator",
    "TorqueActuator",
    "BodyActuator",
    "ActivationCoordinateActuator",
    "PathActuator",
    "HuntCrossleyForce",
    "ElasticFoundationForce",
    "SmoothSphereHalfSpaceForce",
    "ContactForce",
    "MeyerFregly2016Force",
    "EspositoMiller2018Force",
    "AckermannVanDenBogert2010Force"};
const std::set<std::string> kMuscleTypes = {"Thelen2003Muscle",
                                            "Thelen2003Muscle_Deprecated",
                                            "DeGrooteFregly2016Muscle",
                                            "Millard2012EquilibriumMuscle",
                                            "Millard2012AccelerationMuscle",
                                            "Delp1990Muscle_Deprecated",
                                            "Schutte1993Muscle_Deprecated",
                                            "RigidTendonMuscle"};
}  // namespace

void ModelReader::read_forces(const pugi::xml_node& set) {
  for (const pugi::xml_node& f : objects(set)) {
    const std::string t = f.name();
    if (kIdleForces.count(t)) {
      skipped(t);
      continue;
    }
    if (!kMuscleTypes.count(t))
      fail(f,
           "unsupported force element: it would change the statics (supported muscles: Thelen2003Muscle, "
           "DeGrooteFregly2016Muscle, Millard2012EquilibriumMuscle, Millard2012AccelerationMuscle, "
           "Delp1990Muscle_Deprecated, Schutte1993Muscle_Deprecated, RigidTendonMuscle)");
    model_.muscles.push_back(read_muscle(f));
    if (!model_.muscles.back().applies_force) skipped("muscles with appliesForce=false (kept, flagged)");
  }
}

Muscle ModelReader::read_muscle(const pugi::xml_node& f) {
  Muscle m;
  m.name = name_of(f);
  m.type = f.name();
  if (model_.find_muscle(m.name) >= 0) fail(f, "duplicate muscle name");
  m.applies_force = boolean(f, "appliesForce", true);
  m.max_isometric_force = number(f, "max_isometric_force");
  m.optimal_fiber_length = number(f, "optimal_fiber_length");
  m.tendon_slack_length = number(f, "tendon_slack_length");
  m.pennation_angle_at_optimal = number(f, "pennation_angle_at_optimal", 0.0);
  if (!(m.optimal_fiber_length > 0)) fail(f.child("optimal_fiber_length"), "optimal fibre length must be positive");
  if (m.tendon_slack_length < 0) fail(f.child("tendon_slack_length"), "tendon slack length must not be negative");
  if (m.max_isometric_force < 0) fail(f.child("max_isometric_force"), "maximum isometric force must not be negative");
  if (m.pennation_angle_at_optimal < 0 || m.pennation_angle_at_optimal >= std::numbers::pi / 2)
    fail(f.child("pennation_angle_at_optimal"), "pennation angle must be in [0, pi/2) rad");
  const std::string t = m.type;
  if (t == "Thelen2003Muscle" || t == "Thelen2003Muscle_Deprecated") {
    const double k = number(f, "KshapeActive", 0.45);
    if (!(k > 0)) fail(f.child("KshapeActive"), "KshapeActive must be positive");
    m.active_force_length = std::make_shared<ThelenActiveForceLength>(k);
  } else if (t == "DeGrooteFregly2016Muscle") {
    const double s = number(f, "active_force_width_scale", 1.0);
    if (!(s >= 1.0)) fail(f.child("active_force_width_scale"), "active_force_width_scale must be >= 1");
    m.active_force_length = std::make_shared<DeGrooteFreglyActiveForceLength>(s);
  } else if (t == "Millard2012EquilibriumMuscle" || t == "Millard2012AccelerationMuscle") {
    MillardActiveForceLengthParameters p;
    if (const pugi::xml_node c = f.child("ActiveForceLengthCurve")) {
      p.min_norm_active_fiber_length = number(c, "min_norm_active_fiber_length", p.min_norm_active_fiber_length);
      p.transition_norm_fiber_length = number(c, "transition_norm_fiber_length", p.transition_norm_fiber_length);
      p.max_norm_active_fiber_length = number(c, "max_norm_active_fiber_length", p.max_norm_active_fiber_length);
      p.shallow_ascending_slope = number(c, "shallow_ascending_slope", p.shallow_ascending_slope);
      p.minimum_value = number(c, "minimum_value", p.minimum_value);
      if (!(p.min_norm_active_fiber_length >= 0 && p.transition_norm_fiber_length > p.min_norm_active_fiber_length &&
            1.0 > p.transition_norm_fiber_length && p.max_norm_active_fiber_length > 1.0 && p.minimum_value >= 0 &&
            p.shallow_ascending_slope >= 0 &&
            p.shallow_ascending_slope < (1 - p.minimum_value) / (1.0 - p.transition_norm_fiber_length)))
        fail(c,
             "inconsistent curve parameters (need 0 <= min < transition < 1 < max, 0 <= slope < (1-min value)/(1-transition))");
    }
    m.active_force_length = std::make_shared<MillardActiveForceLength>(p);
  } else {
    // Function-valued curve (Delp1990, Schutte1993, RigidTendonMuscle).
    const pugi::xml_node c = f.child("active_force_length_curve");
    const pugi::xml_node fn = c ? function_node(c) : pugi::xml_node();
    if (fn)
      m.active_force_length =
          std::make_shared<FunctionActiveForceLength>(function(fn), t + " active_force_length_curve (" + fn.name() + ")");
    else
      m.active_force_length =
          std::make_shared<FunctionActiveForceLength>(delp_generic_active_force_length_function(), "Delp 1990 generic (default)");
  }
  const pugi::xml_node gp = f.child("GeometryPath");
  if (!gp) fail(f, "muscle has no <GeometryPath>");
  const pugi::xml_node pps = gp.child("PathPointSet");
  for (const pugi::xml_node& pn : objects(pps)) m.points.push_back(read_path_point(pn));
  if (m.points.size() < 2) fail(pps ? pps : gp, "a muscle path needs at least two path points");
  for (const pugi::xml_node& wn : objects(gp.child("PathWrapSet"))) {
    if (std::string(wn.name()) != "PathWrap") fail(wn, "unexpected element in <PathWrapSet>");
    PathWrap w;
    const std::string wo = text(wn, "wrap_object");
    for (std::size_t i = 0; i < model_.wrap_objects.size(); ++i)
      if (model_.wrap_objects[i].name == wo) w.wrap_object = static_cast<int>(i);
    if (w.wrap_object < 0) fail(wn.child("wrap_object") ? wn.child("wrap_object") : wn, "unknown wrap object '" + wo + "'");
    if (wn.child("range")) {
      const auto r = numbers(wn.child("range"));
      if (r.size() != 2) fail(wn.child("range"), "range needs two point numbers");
      w.range_begin = static_cast<int>(r[0]);
      w.range_end = static_cast<int>(r[1]);
      const int np = static_cast<int>(m.points.size());
      if (w.range_begin > np || w.range_end > np || (w.range_begin >= 1 && w.range_end >= 1 && w.range_end < w.range_begin))
        fail(wn.child("range"), "range refers to path points outside 1.." + std::to_string(np));
    }
    m.wraps.push_back(w);
  }
  return m;
}

PathPoint ModelReader::read_path_point(const pugi::xml_node& pn) {
  PathPoint p;
  p.name = name_of(pn);
  const std::string t = pn.name();
  const std::string frame = text(pn, "socket_parent_frame");
  if (frame.empty()) fail(pn, "path point has no <socket_parent_frame>");
  auto [b, X] = resolve_frame(normalize("/", frame), pn.child("socket_parent_frame"));
  p.body = b;
  p.frame = X;
  if (t == "PathPoint") {
    p.kind = PathPointKind::Fixed;
    p.location = vec3(pn, "location");
  } else if (t == "ConditionalPathPoint") {
    p.kind = PathPointKind::Conditional;
    p.location = vec3(pn, "location");
    const std::string c = text(pn, "socket_coordinate");
    if (c.empty()) fail(pn, "ConditionalPathPoint has no <socket_coordinate>");
    p.coordinate = coordinate_index(c, pn.child("socket_coordinate"));
    const auto r = numbers(pn.child("range"));
    if (r.size() != 2 || r[0] > r[1]) fail(pn.child("range") ? pn.child("range") : pn, "range needs two numbers, min <= max");
    p.range_min = r[0];
    p.range_max = r[1];
  } else if (t == "MovingPathPoint") {
    p.kind = PathPointKind::Moving;
    p.location = vec3(pn, "location", Vec3::Zero());
    static const char* kLoc[3] = {"x_location", "y_location", "z_location"};
    static const char* kCoord[3] = {"socket_x_coordinate", "socket_y_coordinate", "socket_z_coordinate"};
    for (int a = 0; a < 3; ++a) {
      const pugi::xml_node ln = pn.child(kLoc[a]);
      if (!ln) continue;
      const pugi::xml_node fn = function_node(ln);
      if (!fn) fail(ln, "no function");
      p.functions[a] = function(fn);
      const std::string c = text(pn, kCoord[a]);
      if (c.empty()) fail(pn, std::string("MovingPathPoint has no <") + kCoord[a] + ">");
      p.coordinates[a] = coordinate_index(c, pn.child(kCoord[a]));
    }
  } else {
    fail(pn, "unsupported path point type (supported: PathPoint, ConditionalPathPoint, MovingPathPoint)");
  }
  return p;
}

void ModelReader::read_wrap_objects(const pugi::xml_node& owner, int body) {
  for (const pugi::xml_node& w : objects(owner.child("WrapObjectSet"))) {
    const std::string t = w.name();
    WrapObject o;
    o.name = name_of(w);
    for (const WrapObject& other : model_.wrap_objects)
      if (other.name == o.name) fail(w, "duplicate wrap object name");
    o.body = body;
    o.active = boolean(w, "active", true);
    o.pose.R = rotation_body_fixed_xyz(vec3(w, "xyz_body_rotation", Vec3::Zero()));
    o.pose.p = vec3(w, "translation", Vec3::Zero());
    if (t == "WrapCylinder") {
      o.shape = WrapShape::Cylinder;
      o.radius = number(w, "radius");
      o.length = number(w, "length", 1.0);
      if (!(o.radius > 0) || o.length < 0) fail(w, "radius must be positive and length non-negative");
    } else if (t == "WrapSphere") {
      o.shape = WrapShape::Sphere;
      o.radius = number(w, "radius");
      if (!(o.radius > 0)) fail(w, "radius must be positive");
    } else if (t == "WrapEllipsoid") {
      o.shape = WrapShape::Ellipsoid;
      o.dimensions = vec3(w, "dimensions");
      if (!(o.dimensions.minCoeff() > 0)) fail(w, "dimensions must be positive");
    } else {
      fail(w, "unsupported wrap object (supported: WrapCylinder, WrapSphere, WrapEllipsoid)");
    }
    const std::string q = text(w, "quadrant");
    if (q.empty() || q == "all") {
      o.quadrant_axis = -1;
      o.quadrant_sign = 0;
    } else {
      std::string s = q;
      int sign = 1;
      if (s[0] == '-' || s[0] == '+') {
        sign = s[0] == '-' ? -1 : 1;
        s = s.substr(1);
      }
      if (s.size() != 1 || std::string("xyzXYZ").find(s[0]) == std::string::npos)
        fail(w.child("quadrant"), "quadrant must be all, x, +x, -x, y, +y, -y, z, +z or -z; found '" + q + "'");
      o.quadrant_axis = std::tolower(s[0]) - 'x';
      o.quadrant_sign = sign;
    }
    model_.wrap_objects.push_back(o);
  }
}
}  // namespace trunkfes
