#include <trunkfes/io/osim_reader.hpp>

#include <fstream>
#include <set>
#include <sstream>

#include <trunkfes/model/error.hpp>

#include "reader.hpp"

namespace trunkfes {
namespace {

// Elements that do not change statics; skipped and counted in one warning.
const std::set<std::string> kNonMechanicalSets = {"MarkerSet", "ContactGeometrySet", "ControllerSet", "ProbeSet", "AnalysisSet"};
}  // namespace

Model ModelReader::read() {
  const pugi::xml_node m = model_element();
  model_.name = m.attribute("name").value();
  model_.source_file = label_;
  read_model(m);
  finish_warnings();
  try {
    compute_tree_structure(model_);  // validates first
    for (std::string& w : degenerate_muscle_warnings(model_)) model_.warnings.push_back(std::move(w));
  } catch (const InputError& e) {
    throw ModelFileError(label_, 0, e.what());
  }
  return std::move(model_);
}

std::string ModelReader::normalize(const std::string& owner, const std::string& rel) {
  std::vector<std::string> parts;
  auto push = [&](const std::string& path) {
    std::string part;
    std::istringstream in(path);
    while (std::getline(in, part, '/')) {
      if (part.empty() || part == ".") continue;
      if (part == "..") {
        if (!parts.empty()) parts.pop_back();
      } else {
        parts.push_back(part);
      }
    }
  };
  if (rel.empty() || rel[0] != '/') push(owner);
  push(rel);
  std::string out;
  for (const auto& p : parts) out += "/" + p;
  return out.empty() ? "/" : out;
}

std::pair<int, Transform> ModelReader::resolve_frame(const std::string& path, const pugi::xml_node& where, int depth) const {
  if (depth > 64) fail(where, "offset frames form a cycle");
  if (auto it = body_paths_.find(path); it != body_paths_.end()) return {it->second, Transform{}};
  if (auto it = frames_.find(path); it != frames_.end()) {
    auto [b, X] = resolve_frame(it->second.parent, it->second.node, depth + 1);
    return {b, X * it->second.offset};
  }
  // OpenSim also finds a frame by its bare name when the path misses.
  const std::string leaf = path.substr(path.find_last_of('/') + 1);
  int hits = 0;
  std::string found;
  for (const auto& [p, b] : body_paths_)
    if (p.substr(p.find_last_of('/') + 1) == leaf) {
      ++hits;
      found = p;
    }
  for (const auto& [p, f] : frames_)
    if (p.substr(p.find_last_of('/') + 1) == leaf) {
      ++hits;
      found = p;
    }
  if (hits == 1) return resolve_frame(found, where, depth + 1);
  fail(where, "frame '" + path + "' is not a body or offset frame of this model");
}

void ModelReader::collect_frames(const pugi::xml_node& container, const std::string& owner_path) {
  for (pugi::xml_node f : container.children()) {
    if (f.type() != pugi::node_element) continue;
    const std::string t = f.name();
    if (t != "PhysicalOffsetFrame") {
      if (t == "Marker" || t == "FrameGeometry" || t == "Mesh") continue;
      fail(f, "unsupported component in a frame list (only PhysicalOffsetFrame is supported)");
    }
    const std::string path = owner_path + "/" + name_of(f);
    FrameDef d;
    d.parent = normalize(path, text(f, "socket_parent"));
    d.offset.p = vec3(f, "translation", Vec3::Zero());
    d.offset.R = rotation_body_fixed_xyz(vec3(f, "orientation", Vec3::Zero()));
    d.node = f;
    frames_[path] = d;
  }
}

void ModelReader::read_model(const pugi::xml_node& m) {
  for (pugi::xml_node c : m.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string t = c.name();
    if (t == "length_units") {
      const std::string u = trim(c.child_value());
      if (!u.empty() && u != "meters" && u != "m") fail(c, "length units must be meters, found '" + u + "'");
    } else if (t == "force_units") {
      const std::string u = trim(c.child_value());
      if (!u.empty() && u != "N" && u != "newtons") fail(c, "force units must be N, found '" + u + "'");
    }
  }
  model_.gravity = vec3(m, "gravity", Vec3(0, -9.80665, 0));

  // Bodies first (their frames and wrap objects), then joints.
  Body ground;
  ground.name = m.child("Ground") ? std::string(m.child("Ground").attribute("name").as_string("ground")) : "ground";
  model_.bodies.push_back(ground);
  body_paths_["/ground"] = 0;
  if (ground.name != "ground") body_paths_["/" + ground.name] = 0;
  for (const pugi::xml_node& b : objects(m.child("BodySet"))) {
    if (std::string(b.name()) != "Body") fail(b, "unsupported body type (expected <Body>)");
    Body body;
    body.name = name_of(b);
    if (model_.find_body(body.name) >= 0) fail(b, "duplicate body name");
    body.mass = number(b, "mass", 0.0);
    if (body.mass < 0) fail(b.child("mass"), "mass must not be negative");
    body.mass_center = vec3(b, "mass_center", Vec3::Zero());
    if (b.child("inertia")) {
      const auto in = numbers(b.child("inertia"));
      if (in.size() != 6) fail(b.child("inertia"), "expected 6 numbers (Ixx Iyy Izz Ixy Ixz Iyz)");
      std::copy(in.begin(), in.end(), body.inertia.begin());
    }
    body_paths_["/bodyset/" + body.name] = static_cast<int>(model_.bodies.size());
    model_.bodies.push_back(body);
    collect_frames(b.child("components"), "/bodyset/" + body.name);
  }
  collect_frames(m.child("components"), "");
  for (const pugi::xml_node& j : objects(m.child("JointSet"))) {
    const std::string jp = "/jointset/" + name_of(j);
    collect_frames(j.child("frames"), jp);
  }
  // Wrap objects (on ground and bodies).
  read_wrap_objects(m.child("Ground"), 0);
  for (const pugi::xml_node& b : objects(m.child("BodySet"))) read_wrap_objects(b, model_.find_body(b.attribute("name").value()));

  for (const auto& [path, def] : frames_)
    if (path.rfind("/jointset/", 0) != 0) {
      auto [b, X] = resolve_frame(path, def.node);
      model_.frames.push_back({path, b, X});
    }
  read_joints(m.child("JointSet"));
  read_constraints(m.child("ConstraintSet"));
  read_forces(m.child("ForceSet"));
  for (pugi::xml_node c : m.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string t = c.name();
    if (kNonMechanicalSets.count(t)) {
      const auto n = objects(c).size();
      if (n) skipped_[t] += static_cast<int>(n);
    } else if (t == "ComponentSet") {
      for (const pugi::xml_node& o : objects(c)) fail(o, "unsupported component in <ComponentSet>");
    }
  }
}

void ModelReader::finish_warnings() {
  if (skipped_.empty()) return;
  std::ostringstream s;
  s << "skipped elements that do not affect statics:";
  bool first = true;
  for (const auto& [what, n] : skipped_) {
    s << (first ? " " : ", ") << what << " (" << n << ")";
    first = false;
  }
  model_.warnings.push_back(s.str());
}

Model read_osim_string(const std::string& xml, const std::string& label) { return ModelReader(xml, label).read(); }

Model read_osim_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelFileError(path, 0, "cannot open the model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ModelFileError(path, 0, "cannot read the model file");
  const std::string text = ss.str();
  return read_osim_string(text, path);
}

}  // namespace trunkfes
