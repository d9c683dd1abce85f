#include <algorithm>
#include <cmath>
#include <set>

#include <trunkfes/io/osim_reader.hpp>  // ModelFileError
#include <trunkfes/model/error.hpp>

#include "reader.hpp"

namespace trunkfes {

int ModelReader::coordinate_index(const std::string& ref, const pugi::xml_node& where) const {
  const std::string leaf = ref.substr(ref.find_last_of('/') + 1);
  const int c = model_.find_coordinate(leaf);
  if (c < 0) fail(where, "unknown coordinate '" + ref + "'");
  return c;
}

void ModelReader::read_joints(const pugi::xml_node& set) {
  struct Pending {
    Joint joint;
    pugi::xml_node node;
  };
  std::vector<Pending> pending;
  for (const pugi::xml_node& jn : objects(set)) {
    Joint j;
    j.name = name_of(jn);
    j.type = jn.name();
    if (model_.find_joint(j.name) >= 0) fail(jn, "duplicate joint name");
    const std::string jp = "/jointset/" + j.name;
    const std::string parent = text(jn, "socket_parent_frame"), child = text(jn, "socket_child_frame");
    if (parent.empty() || child.empty()) fail(jn, "joint needs <socket_parent_frame> and <socket_child_frame>");
    auto [pb, X_PF] = resolve_frame(normalize(jp, parent), jn.child("socket_parent_frame"));
    auto [cb, X_BM] = resolve_frame(normalize(jp, child), jn.child("socket_child_frame"));
    if (cb == 0) fail(jn, "the child frame of a joint must not be on ground");
    if (pb == cb) fail(jn, "parent and child frames are on the same body");
    j.parent_body = pb;
    j.child_body = cb;
    j.parent_offset = X_PF;
    j.child_offset = X_BM;
    // Coordinates of this joint.
    for (pugi::xml_node cn : jn.child("coordinates").children("Coordinate")) {
      Coordinate c;
      c.name = name_of(cn);
      if (model_.find_coordinate(c.name) >= 0) fail(cn, "duplicate coordinate name");
      c.joint = static_cast<int>(model_.joints.size() + pending.size());
      c.default_value = number(cn, "default_value", 0.0);
      if (cn.child("range")) {
        const auto r = numbers(cn.child("range"));
        if (r.size() != 2 || r[0] > r[1]) fail(cn.child("range"), "range needs two numbers, min <= max");
        c.range_min = r[0];
        c.range_max = r[1];
      }
      c.clamped = boolean(cn, "clamped", false);
      c.locked = boolean(cn, "locked", false);
      c.prescribed = boolean(cn, "prescribed", false);
      j.coordinates.push_back(static_cast<int>(model_.coordinates.size()));
      model_.coordinates.push_back(c);
    }
    for (pugi::xml_node other : jn.child("coordinates").children())
      if (other.type() == pugi::node_element && std::string(other.name()) != "Coordinate")
        fail(other, "unexpected element in <coordinates>");
    set_joint_axes(jn, j);
    pending.push_back({j, jn});
  }
  // Tree order from ground; coordinates keep their file order.
  std::vector<bool> placed(model_.bodies.size(), false);
  placed[0] = true;
  std::vector<bool> used(pending.size(), false);
  std::vector<int> old_to_new(pending.size(), -1);
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (used[i] || !placed[pending[i].joint.parent_body]) continue;
      const int child = pending[i].joint.child_body;
      if (placed[child])
        fail(pending[i].node,
             "body '" + model_.bodies[child].name + "' is the child of two joints (closed loops are not supported)");
      placed[child] = true;
      used[i] = true;
      progress = true;
      old_to_new[i] = static_cast<int>(model_.joints.size());
      model_.bodies[child].parent_joint = static_cast<int>(model_.joints.size());
      model_.joints.push_back(pending[i].joint);
    }
  }
  for (std::size_t i = 0; i < pending.size(); ++i)
    if (!used[i])
      fail(pending[i].node,
           "joint is not connected to ground through its parent (reversed or floating joints are not supported)");
  for (Coordinate& c : model_.coordinates) c.joint = old_to_new[c.joint];
  for (std::size_t b = 1; b < model_.bodies.size(); ++b)
    if (model_.bodies[b].parent_joint < 0)
      throw ModelFileError(label_, 0, "body '" + model_.bodies[b].name + "' has no joint connecting it to the model");
}

void ModelReader::set_joint_axes(const pugi::xml_node& jn, Joint& j) {
  const std::string t = j.type;
  auto identity = std::make_shared<LinearFunction>(1.0, 0.0);
  auto need = [&](std::size_t n) {
    if (j.coordinates.size() != n)
      fail(jn, t + " needs " + std::to_string(n) + " coordinate(s), found " + std::to_string(j.coordinates.size()));
  };
  auto rot = [&](int i, const Vec3& axis, int coord) { j.rotation[i] = {axis, identity, coord}; };
  auto trans = [&](int i, const Vec3& axis, int coord) { j.translation[i] = {axis, identity, coord}; };
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  auto& cs = j.coordinates;
  if (t == "CustomJoint") {
    read_spatial_transform(jn, j);
  } else if (t == "WeldJoint") {
    need(0);
  } else if (t == "PinJoint") {
    need(1);
    rot(0, Z, cs[0]);
  } else if (t == "SliderJoint") {
    need(1);
    trans(0, X, cs[0]);
  } else if (t == "UniversalJoint") {
    need(2);
    rot(0, X, cs[0]);
    rot(1, Y, cs[1]);
  } else if (t == "BallJoint" || t == "GimbalJoint") {
    need(3);  // body-fixed X-Y-Z angles
    rot(0, X, cs[0]);
    rot(1, Y, cs[1]);
    rot(2, Z, cs[2]);
  } else if (t == "FreeJoint") {
    need(6);
    rot(0, X, cs[0]);
    rot(1, Y, cs[1]);
    rot(2, Z, cs[2]);
    trans(0, X, cs[3]);
    trans(1, Y, cs[4]);
    trans(2, Z, cs[5]);
  } else if (t == "PlanarJoint") {
    need(3);
    rot(0, Z, cs[0]);
    trans(0, X, cs[1]);
    trans(1, Y, cs[2]);
  } else {
    fail(jn,
         "unsupported joint type (supported: CustomJoint, PinJoint, SliderJoint, WeldJoint, UniversalJoint, "
         "BallJoint, GimbalJoint, FreeJoint, PlanarJoint)");
  }
  // Motion type of each coordinate from the axes it drives.
  for (int c : j.coordinates) {
    bool r = false, tr = false;
    for (const auto& a : j.rotation) r |= a.coordinate == c;
    for (const auto& a : j.translation) tr |= a.coordinate == c;
    model_.coordinates[c].motion_type = r && tr ? MotionType::Coupled : (tr ? MotionType::Translational : MotionType::Rotational);
  }
}

void ModelReader::read_spatial_transform(const pugi::xml_node& jn, Joint& j) {
  const pugi::xml_node st = jn.child("SpatialTransform");
  if (!st) fail(jn, "CustomJoint has no <SpatialTransform>");
  static const char* kNames[6] = {"rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  for (pugi::xml_node ta : st.children()) {
    if (ta.type() != pugi::node_element) continue;
    if (std::string(ta.name()) != "TransformAxis") fail(ta, "unexpected element in <SpatialTransform>");
    const std::string nm = name_of(ta);
    int slot = -1;
    for (int i = 0; i < 6; ++i)
      if (nm == kNames[i]) slot = i;
    if (slot < 0) fail(ta, "TransformAxis name must be rotation1-3 or translation1-3");
    TransformAxis a;
    a.axis = vec3(ta, "axis");
    const auto coords = words(text(ta, "coordinates"));
    if (coords.size() > 1) fail(ta, "functions of more than one coordinate are not supported");
    if (coords.size() == 1) {
      a.coordinate = coordinate_index(coords[0], ta.child("coordinates"));
      if (std::find(j.coordinates.begin(), j.coordinates.end(), a.coordinate) == j.coordinates.end())
        fail(ta, "coordinate '" + coords[0] + "' does not belong to this joint");
    }
    const pugi::xml_node fn = function_node(ta, {"coordinates", "axis"});
    if (fn) {
      a.function = function(fn);
    } else if (a.coordinate >= 0) {
      a.function = std::make_shared<LinearFunction>(1.0, 0.0);
    }
    if (a.function) {
      const auto* k = dynamic_cast<const ConstantFunction*>(a.function.get());
      const bool zero_constant = k && k->constant() == 0.0 && a.coordinate < 0;
      if (zero_constant) {
        a.function.reset();  // no displacement: the axis does not matter
      } else {
        if (a.axis.norm() < 1e-12) fail(ta.child("axis"), "axis must not be zero");
        a.axis.normalize();
      }
    }
    (slot < 3 ? j.rotation[slot] : j.translation[slot - 3]) = a;
  }
}

void ModelReader::read_constraints(const pugi::xml_node& set) {
  struct Pending {
    CouplerConstraint c;
    pugi::xml_node node;
  };
  std::vector<Pending> pending;
  for (const pugi::xml_node& cn : objects(set)) {
    const std::string t = cn.name();
    const bool enforced = boolean(cn, "isEnforced", !boolean(cn, "isDisabled", false));
    if (!enforced) {
      skipped("disabled constraints");
      continue;
    }
    if (t != "CoordinateCouplerConstraint")
      fail(cn, "unsupported constraint (only CoordinateCouplerConstraint is supported); disable it to load the model");
    CouplerConstraint c;
    c.name = name_of(cn);
    const auto ind = words(text(cn, "independent_coordinate_names"));
    if (ind.size() != 1) fail(cn, "exactly one independent coordinate is supported, found " + std::to_string(ind.size()));
    c.independent = coordinate_index(ind[0], cn.child("independent_coordinate_names"));
    const std::string dep = text(cn, "dependent_coordinate_name");
    if (dep.empty()) fail(cn, "missing <dependent_coordinate_name>");
    c.dependent = coordinate_index(dep, cn.child("dependent_coordinate_name"));
    if (c.dependent == c.independent) fail(cn, "a coordinate cannot depend on itself");
    if (model_.coordinates[c.dependent].coupler >= 0) fail(cn, "coordinate '" + dep + "' is already driven by another coupler");
    const pugi::xml_node fn = function_node(cn.child("coupled_coordinates_function"));
    if (!fn) fail(cn, "missing <coupled_coordinates_function>");
    c.function = function(fn);
    c.scale_factor = number(cn, "scale_factor", 1.0);
    model_.coordinates[c.dependent].coupler = static_cast<int>(pending.size());
    pending.push_back({c, cn});
  }
  // Evaluation order: a coupler after any coupler that drives its independent coordinate.
  std::vector<bool> done(pending.size(), false);
  std::vector<int> order;  // evaluation order: a coupler after the one that drives its independent coordinate
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (done[i]) continue;
      const int src = model_.coordinates[pending[i].c.independent].coupler;
      if (src >= 0 && !done[src]) continue;
      done[i] = true;
      progress = true;
      order.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < pending.size(); ++i)
    if (!done[i]) fail(pending[i].node, "coupler constraints form a cycle");
  std::vector<int> new_index(pending.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    new_index[order[k]] = static_cast<int>(k);
    model_.couplers.push_back(pending[order[k]].c);
  }
  for (Coordinate& c : model_.coordinates)
    if (c.coupler >= 0) c.coupler = new_index[c.coupler];
}
}  // namespace trunkfes
