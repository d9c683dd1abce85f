#include <trunkfes/io/osim_writer.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {

// Shortest text that reads back to the same double.
std::string num(double v) { return format_number(v); }
std::string nums(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + num(v[i]);
  return s;
}
std::string vec(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
// Orientation angles computed from a rotation matrix: below 1e-15 rad they are the conversion's
// round-off (or a -0), written as 0.
std::string angles(const Mat3& R) {
  Vec3 a = body_fixed_xyz_angles(R);
  for (int i = 0; i < 3; ++i)
    if (std::abs(a[i]) < 1e-15) a[i] = 0.0;
  return vec(a);
}

void text_child(pugi::xml_node n, const char* name, const std::string& value) {
  n.append_child(name).append_child(pugi::node_pcdata).set_value(value.c_str());
}

std::string body_path(const Model& m, int b) { return b == 0 ? "/ground" : "/bodyset/" + m.bodies[b].name; }

std::string coordinate_path(const Model& m, int c) {
  return "/jointset/" + m.joints[m.coordinates[c].joint].name + "/" + m.coordinates[c].name;
}

void write_function(pugi::xml_node parent, const Function& f, const char* name = "function") {
  pugi::xml_node n = parent.append_child(f.type_name().c_str());
  n.append_attribute("name") = name;
  if (const auto* k = dynamic_cast<const ConstantFunction*>(&f)) {
    text_child(n, "value", num(k->constant()));
  } else if (const auto* l = dynamic_cast<const LinearFunction*>(&f)) {
    text_child(n, "coefficients", num(l->slope()) + " " + num(l->intercept()));
  } else if (const auto* s = dynamic_cast<const CubicSpline*>(&f)) {
    text_child(n, "x", nums(s->x()));
    text_child(n, "y", nums(s->y()));
  } else if (const auto* p = dynamic_cast<const PiecewiseLinearFunction*>(&f)) {
    text_child(n, "x", nums(p->x()));
    text_child(n, "y", nums(p->y()));
  } else if (const auto* q = dynamic_cast<const PolynomialFunction*>(&f)) {
    text_child(n, "coefficients", nums(q->coefficients()));
  } else if (const auto* mf = dynamic_cast<const MultiplierFunction*>(&f)) {
    write_function(n.append_child("function"), *mf->inner());
    text_child(n, "scale", num(mf->scale()));
  } else if (const auto* sn = dynamic_cast<const SineFunction*>(&f)) {
    text_child(n, "amplitude", num(sn->amplitude()));
    text_child(n, "omega", num(sn->omega()));
    text_child(n, "phase", num(sn->phase()));
    text_child(n, "offset", num(sn->offset()));
  } else {
    throw InputError("cannot write function of type " + f.type_name());
  }
}

void write_offset_frame(pugi::xml_node parent, const std::string& name, const std::string& socket, const Transform& X) {
  pugi::xml_node f = parent.append_child("PhysicalOffsetFrame");
  f.append_attribute("name") = name.c_str();
  text_child(f, "socket_parent", socket);
  text_child(f, "translation", vec(X.p));
  text_child(f, "orientation", angles(X.R));
}

bool is_identity(const Transform& X) { return X.p == Vec3::Zero() && X.R == Mat3::Identity(); }

// Unit axes completing the used ones (kept) to an independent set, as OpenSim's
// SpatialTransform requires of the axes no coordinate drives.
std::array<Vec3, 3> complete_axes(const std::array<TransformAxis, 3>& axes) {
  std::array<Vec3, 3> out;
  std::vector<Vec3> used;
  for (int i = 0; i < 3; ++i) {
    out[i] = axes[i].axis;
    if (axes[i].function) used.push_back(axes[i].axis.normalized());
  }
  const Vec3 candidates[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (int i = 0; i < 3; ++i) {
    if (axes[i].function) continue;
    for (const Vec3& c : candidates) {
      Vec3 v = c;
      for (const Vec3& u : used) v -= v.dot(u) * u;
      if (v.norm() > 0.5) {
        out[i] = v.normalized();
        used.push_back(out[i]);
        break;
      }
    }
  }
  return out;
}

void write_transform_axes(pugi::xml_node st, const Model& m, const std::array<TransformAxis, 3>& axes, const char* kind) {
  const std::array<Vec3, 3> dirs = complete_axes(axes);
  for (int i = 0; i < 3; ++i) {
    pugi::xml_node ta = st.append_child("TransformAxis");
    ta.append_attribute("name") = (std::string(kind) + std::to_string(i + 1)).c_str();
    text_child(ta, "coordinates", axes[i].coordinate >= 0 ? m.coordinates[axes[i].coordinate].name : "");
    text_child(ta, "axis", vec(dirs[i]));
    if (axes[i].function)
      write_function(ta, *axes[i].function);
    else
      write_function(ta, ConstantFunction(0.0));
  }
}

void write_wrap_objects(pugi::xml_node owner, const Model& m, int body) {
  pugi::xml_node set = owner.append_child("WrapObjectSet");
  set.append_attribute("name") = "wrapobjectset";
  pugi::xml_node objs = set.append_child("objects");
  for (const WrapObject& w : m.wrap_objects) {
    if (w.body != body) continue;
    const char* type = w.shape == WrapShape::Cylinder ? "WrapCylinder"
                       : w.shape == WrapShape::Sphere ? "WrapSphere"
                                                      : "WrapEllipsoid";
    pugi::xml_node n = objs.append_child(type);
    n.append_attribute("name") = w.name.c_str();
    text_child(n, "active", w.active ? "true" : "false");
    text_child(n, "xyz_body_rotation", angles(w.pose.R));
    text_child(n, "translation", vec(w.pose.p));
    std::string quadrant = "all";
    if (w.quadrant_axis >= 0) quadrant = std::string(w.quadrant_sign < 0 ? "-" : "+") + static_cast<char>('x' + w.quadrant_axis);
    text_child(n, "quadrant", quadrant);
    if (w.shape == WrapShape::Ellipsoid) {
      text_child(n, "dimensions", vec(w.dimensions));
    } else {
      text_child(n, "radius", num(w.radius));
      if (w.shape == WrapShape::Cylinder) text_child(n, "length", num(w.length));
    }
  }
}

// Path points whose parent frame is an offset frame that cannot be folded into
// the location (moving points): the extra frames each body needs.
struct ExtraFrame {
  std::string name;
  Transform pose;
};

std::string frame_leaf(const Frame& f) { return f.path.substr(f.path.find_last_of('/') + 1); }

// A named frame of the model on the point's body with exactly the point's frame pose (the
// reader resolved both from the same element), if there is one: the point is written on it.
const Frame* named_frame_of(const Model& m, const PathPoint& p) {
  for (const Frame& f : m.frames)
    if (f.body == p.body && f.pose.p == p.frame.p && f.pose.R == p.frame.R) return &f;
  return nullptr;
}
std::string point_frame_name(const Model& m, const Muscle& mu, const PathPoint& p) {
  const Frame* f = named_frame_of(m, p);
  return f ? frame_leaf(*f) : mu.name + "-" + p.name + "-frame";
}

void write_path_point(pugi::xml_node objs, const Model& m, const Muscle& mu, const PathPoint& p) {
  const char* type = p.kind == PathPointKind::Fixed         ? "PathPoint"
                     : p.kind == PathPointKind::Conditional ? "ConditionalPathPoint"
                                                            : "MovingPathPoint";
  pugi::xml_node n = objs.append_child(type);
  n.append_attribute("name") = p.name.c_str();
  const bool offset = p.kind == PathPointKind::Moving && !is_identity(p.frame);
  text_child(n, "socket_parent_frame", offset ? body_path(m, p.body) + "/" + point_frame_name(m, mu, p) : body_path(m, p.body));
  if (p.kind != PathPointKind::Moving) {
    text_child(n, "location", vec(p.frame.apply(p.location)));
    if (p.kind == PathPointKind::Conditional) {
      text_child(n, "socket_coordinate", coordinate_path(m, p.coordinate));
      text_child(n, "range", num(p.range_min) + " " + num(p.range_max));
    }
    return;
  }
  static const char* kLoc[3] = {"x_location", "y_location", "z_location"};
  static const char* kCoord[3] = {"socket_x_coordinate", "socket_y_coordinate", "socket_z_coordinate"};
  int any = -1;
  for (int a = 0; a < 3; ++a)
    if (p.functions[a]) any = p.coordinates[a];
  for (int a = 0; a < 3; ++a) {
    // An axis no function moves is a constant of one of the point's coordinates.
    const ConstantFunction fixed(p.location[a]);
    write_function(n.append_child(kLoc[a]), p.functions[a] ? *p.functions[a] : static_cast<const Function&>(fixed));
    text_child(n, kCoord[a], coordinate_path(m, p.functions[a] ? p.coordinates[a] : any));
  }
}

void write_muscle(pugi::xml_node objs, const Model& m, const Muscle& mu) {
  pugi::xml_node n = objs.append_child(mu.type.c_str());
  n.append_attribute("name") = mu.name.c_str();
  text_child(n, "appliesForce", mu.applies_force ? "true" : "false");
  pugi::xml_node gp = n.append_child("GeometryPath");
  gp.append_attribute("name") = "path";
  pugi::xml_node pps = gp.append_child("PathPointSet");
  pugi::xml_node pobjs = pps.append_child("objects");
  for (const PathPoint& p : mu.points) write_path_point(pobjs, m, mu, p);
  pugi::xml_node pws = gp.append_child("PathWrapSet");
  pugi::xml_node wobjs = pws.append_child("objects");
  for (std::size_t i = 0; i < mu.wraps.size(); ++i) {
    const PathWrap& w = mu.wraps[i];
    pugi::xml_node pw = wobjs.append_child("PathWrap");
    pw.append_attribute("name") = (mu.name + "-wrap" + std::to_string(i + 1)).c_str();
    text_child(pw, "wrap_object", m.wrap_objects[w.wrap_object].name);
    text_child(pw, "method", "hybrid");
    text_child(pw, "range", std::to_string(w.range_begin) + " " + std::to_string(w.range_end));
  }
  text_child(n, "max_isometric_force", num(mu.max_isometric_force));
  text_child(n, "optimal_fiber_length", num(mu.optimal_fiber_length));
  text_child(n, "tendon_slack_length", num(mu.tendon_slack_length));
  text_child(n, "pennation_angle_at_optimal", num(mu.pennation_angle_at_optimal));
  const ActiveForceLengthCurve* curve = mu.active_force_length.get();
  if (const auto* t = dynamic_cast<const ThelenActiveForceLength*>(curve)) {
    text_child(n, "KshapeActive", num(t->kshape_active()));
  } else if (const auto* d = dynamic_cast<const DeGrooteFreglyActiveForceLength*>(curve)) {
    text_child(n, "active_force_width_scale", num(d->width_scale()));
  } else if (const auto* mi = dynamic_cast<const MillardActiveForceLength*>(curve)) {
    const MillardActiveForceLengthParameters& p = mi->parameters();
    pugi::xml_node c = n.append_child("ActiveForceLengthCurve");
    c.append_attribute("name") = "ActiveForceLengthCurve";
    text_child(c, "min_norm_active_fiber_length", num(p.min_norm_active_fiber_length));
    text_child(c, "transition_norm_fiber_length", num(p.transition_norm_fiber_length));
    text_child(c, "max_norm_active_fiber_length", num(p.max_norm_active_fiber_length));
    text_child(c, "shallow_ascending_slope", num(p.shallow_ascending_slope));
    text_child(c, "minimum_value", num(p.minimum_value));
  } else if (const auto* f = dynamic_cast<const FunctionActiveForceLength*>(curve)) {
    write_function(n.append_child("active_force_length_curve"), *f->function());
    // trunkfes has no passive fibre force (the reference study's model: passive moments are lumped at the
    // joints); without this curve OpenSim would give a RigidTendonMuscle its default one.
    if (mu.type == "RigidTendonMuscle") write_function(n.append_child("passive_force_length_curve"), ConstantFunction(0.0));
  } else {
    throw InputError("muscle '" + mu.name + "': cannot write its active force-length curve");
  }
}

// Offset frames per body: the model's named frames, and those moving path points need.
std::map<int, std::vector<ExtraFrame>> offset_frames(const Model& m) {
  std::map<int, std::vector<ExtraFrame>> frames;
  for (const Frame& f : m.frames) frames[f.body].push_back({frame_leaf(f), f.pose});
  for (const Muscle& mu : m.muscles)
    for (const PathPoint& p : mu.points)
      if (p.kind == PathPointKind::Moving && !is_identity(p.frame) && !named_frame_of(m, p))
        frames[p.body].push_back({point_frame_name(m, mu, p), p.frame});
  return frames;
}

void write_bodies(pugi::xml_node model, const Model& m) {
  std::map<int, std::vector<ExtraFrame>> frames = offset_frames(m);
  pugi::xml_node bodies = model.append_child("BodySet");
  bodies.append_attribute("name") = "bodyset";
  pugi::xml_node bobjs = bodies.append_child("objects");
  for (std::size_t b = 1; b < m.bodies.size(); ++b) {
    const Body& body = m.bodies[b];
    pugi::xml_node n = bobjs.append_child("Body");
    n.append_attribute("name") = body.name.c_str();
    text_child(n, "mass", num(body.mass));
    text_child(n, "mass_center", vec(body.mass_center));
    text_child(n, "inertia", nums({body.inertia.begin(), body.inertia.end()}));
    pugi::xml_node comps = n.append_child("components");
    for (const ExtraFrame& f : frames[static_cast<int>(b)]) write_offset_frame(comps, f.name, "..", f.pose);
    write_wrap_objects(n, m, static_cast<int>(b));
  }
  if (!frames[0].empty()) {  // frames on ground live in the model's components
    pugi::xml_node comps = model.append_child("components");
    for (const ExtraFrame& f : frames[0]) write_offset_frame(comps, f.name, "/ground", f.pose);
  }
}

void write_coordinates(pugi::xml_node joint, const Model& m, const Joint& j) {
  pugi::xml_node coords = joint.append_child("coordinates");
  for (int c : j.coordinates) {
    const Coordinate& co = m.coordinates[c];
    pugi::xml_node cn = coords.append_child("Coordinate");
    cn.append_attribute("name") = co.name.c_str();
    text_child(cn, "default_value", num(co.default_value));
    text_child(cn, "default_speed_value", "0");
    if (co.range_min > -1e299 && co.range_max < 1e299) text_child(cn, "range", num(co.range_min) + " " + num(co.range_max));
    text_child(cn, "clamped", co.clamped ? "true" : "false");
    text_child(cn, "locked", co.locked ? "true" : "false");
    text_child(cn, "prescribed", co.prescribed ? "true" : "false");
  }
}

// Every joint with coordinates or moving axes as a CustomJoint, every other as a WeldJoint.
void write_joints(pugi::xml_node model, const Model& m) {
  pugi::xml_node joints = model.append_child("JointSet");
  joints.append_attribute("name") = "jointset";
  pugi::xml_node jobjs = joints.append_child("objects");
  for (const Joint& j : m.joints) {
    const bool weld = j.coordinates.empty() &&
                      std::none_of(j.rotation.begin(), j.rotation.end(), [](const auto& a) { return bool(a.function); }) &&
                      std::none_of(j.translation.begin(), j.translation.end(), [](const auto& a) { return bool(a.function); });
    pugi::xml_node n = jobjs.append_child(weld ? "WeldJoint" : "CustomJoint");
    n.append_attribute("name") = j.name.c_str();
    const std::string pf = (j.parent_body == 0 ? std::string("ground") : m.bodies[j.parent_body].name) + "_offset";
    const std::string cf = m.bodies[j.child_body].name + "_offset";
    text_child(n, "socket_parent_frame", pf);
    text_child(n, "socket_child_frame", cf);
    write_coordinates(n, m, j);
    pugi::xml_node fr = n.append_child("frames");
    write_offset_frame(fr, pf, body_path(m, j.parent_body), j.parent_offset);
    write_offset_frame(fr, cf, body_path(m, j.child_body), j.child_offset);
    if (!weld) {
      pugi::xml_node st = n.append_child("SpatialTransform");
      write_transform_axes(st, m, j.rotation, "rotation");
      write_transform_axes(st, m, j.translation, "translation");
    }
  }
}

void write_couplers(pugi::xml_node model, const Model& m) {
  pugi::xml_node cons = model.append_child("ConstraintSet");
  cons.append_attribute("name") = "constraintset";
  pugi::xml_node cobjs = cons.append_child("objects");
  for (const CouplerConstraint& c : m.couplers) {
    pugi::xml_node n = cobjs.append_child("CoordinateCouplerConstraint");
    n.append_attribute("name") = c.name.c_str();
    text_child(n, "isEnforced", "true");
    write_function(n.append_child("coupled_coordinates_function"), *c.function);
    text_child(n, "independent_coordinate_names", m.coordinates[c.independent].name);
    text_child(n, "dependent_coordinate_name", m.coordinates[c.dependent].name);
    text_child(n, "scale_factor", num(c.scale_factor));
  }
}

}  // namespace

std::string osim_text(const Model& m, const std::string& credits, const std::string& publications) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("OpenSimDocument");
  root.append_attribute("Version") = "40000";
  pugi::xml_node model = root.append_child("Model");
  model.append_attribute("name") = m.name.c_str();
  text_child(model, "credits", credits);
  if (!publications.empty()) text_child(model, "publications", publications);
  pugi::xml_node ground = model.append_child("Ground");
  ground.append_attribute("name") = "ground";
  write_wrap_objects(ground, m, 0);
  text_child(model, "gravity", vec(m.gravity));
  text_child(model, "length_units", "meters");
  text_child(model, "force_units", "N");
  write_bodies(model, m);
  write_joints(model, m);
  write_couplers(model, m);
  pugi::xml_node forces = model.append_child("ForceSet");
  forces.append_attribute("name") = "forceset";
  pugi::xml_node fobjs = forces.append_child("objects");
  for (const Muscle& mu : m.muscles) write_muscle(fobjs, m, mu);
  std::ostringstream out;
  doc.save(out, "\t", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

void write_osim_file(const Model& model, const std::string& path, const std::string& credits, const std::string& publications) {
  write_file_atomically(path, osim_text(model, credits, publications));
}

}  // namespace trunkfes
