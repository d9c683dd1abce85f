#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/error.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <set>
#include <sstream>

namespace trunkfes {
namespace {

// Elements that do not change statics; skipped and counted in one warning.
const std::set<std::string> kNonMechanicalSets = {"MarkerSet", "ContactGeometrySet", "ControllerSet", "ProbeSet", "AnalysisSet"};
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
const std::set<std::string> kFunctionTypes = {
    "Constant",           "LinearFunction",     "SimmSpline", "NaturalCubicSpline", "PiecewiseLinearFunction",
    "PolynomialFunction", "MultiplierFunction", "Sine"};

struct FrameDef {
  std::string parent;  // resolved absolute path of the socket_parent
  Transform offset;
  pugi::xml_node node;
};

class Reader {
 public:
  Reader(const std::string& text, std::string label) : text_(text), label_(std::move(label)) {
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') newlines_.push_back(i);
  }

  Model read() {
    const pugi::xml_parse_result ok = doc_.load_buffer(text_.data(), text_.size(), pugi::parse_default);
    if (!ok) throw ModelFileError(label_, line_at(ok.offset), std::string("not well-formed XML: ") + ok.description());
    const pugi::xml_node root = doc_.document_element();
    if (std::string(root.name()) != "OpenSimDocument")
      fail(root, "the root element is <" + std::string(root.name()) + ">, expected <OpenSimDocument>");
    const pugi::xml_attribute version = root.attribute("Version");
    if (!version) fail(root, "<OpenSimDocument> has no Version attribute");
    const int v = version.as_int(-1);
    if (v < 30000)
      fail(root, "OpenSim document Version " + std::string(version.value()) +
                     " is older than OpenSim 4 (30000); open and save it in OpenSim 4 first");
    const pugi::xml_node m = root.child("Model");
    if (!m) fail(root, "no <Model> element");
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

 private:
  // ------------------------------------------------------------- messages
  int line_at(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    return static_cast<int>(std::upper_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(offset)) -
                            newlines_.begin()) +
           1;
  }
  int line_of(const pugi::xml_node& n) const { return line_at(n.offset_debug()); }
  static std::string describe(const pugi::xml_node& n) {
    std::string s = "<" + std::string(n.name());
    if (n.attribute("name")) s += " name=\"" + std::string(n.attribute("name").value()) + "\"";
    return s + ">";
  }
  [[noreturn]] void fail(const pugi::xml_node& n, const std::string& msg) const {
    // Name the nearest named ancestor too, so "<location>" errors say which point.
    std::string where = describe(n);
    for (pugi::xml_node p = n.parent(); p && p.type() == pugi::node_element; p = p.parent())
      if (p.attribute("name") && p != n) {
        if (!n.attribute("name")) where += " in " + describe(p);
        break;
      }
    throw ModelFileError(label_, line_of(n), where + ": " + msg);
  }
  void skipped(const std::string& what) { ++skipped_[what]; }

  // --------------------------------------------------------------- values
  static std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
  }
  std::vector<double> numbers(const pugi::xml_node& n) const {
    std::vector<double> out;
    const std::string text = n.child_value();
    const char* p = text.c_str();
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (!*p) break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || (*end && *end != ' ' && *end != '\t' && *end != '\n' && *end != '\r'))
        fail(n, "expected numbers, found '" + trim(text) + "'");
      if (!std::isfinite(v) || errno == ERANGE) fail(n, "value is not a finite number: '" + trim(text) + "'");
      out.push_back(v);
      p = end;
    }
    return out;
  }
  double number(const pugi::xml_node& parent, const char* tag, std::optional<double> fallback = {}) const {
    const pugi::xml_node n = parent.child(tag);
    if (!n) {
      if (fallback) return *fallback;
      fail(parent, std::string("missing <") + tag + ">");
    }
    const auto v = numbers(n);
    if (v.size() != 1) fail(n, "expected one number, found " + std::to_string(v.size()));
    return v[0];
  }
  Vec3 vec3(const pugi::xml_node& parent, const char* tag, std::optional<Vec3> fallback = {}) const {
    const pugi::xml_node n = parent.child(tag);
    if (!n) {
      if (fallback) return *fallback;
      fail(parent, std::string("missing <") + tag + ">");
    }
    const auto v = numbers(n);
    if (v.size() != 3) fail(n, "expected 3 numbers, found " + std::to_string(v.size()));
    return {v[0], v[1], v[2]};
  }
  bool boolean(const pugi::xml_node& parent, const char* tag, bool fallback) const {
    const pugi::xml_node n = parent.child(tag);
    if (!n) return fallback;
    const std::string t = trim(n.child_value());
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    fail(n, "expected true or false, found '" + t + "'");
  }
  std::string text(const pugi::xml_node& parent, const char* tag) const { return trim(parent.child(tag).child_value()); }
  static std::vector<std::string> words(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
  }
  static std::vector<pugi::xml_node> objects(const pugi::xml_node& set) {
    std::vector<pugi::xml_node> out;
    for (pugi::xml_node c : set.child("objects").children())
      if (c.type() == pugi::node_element) out.push_back(c);
    return out;
  }
  std::string name_of(const pugi::xml_node& n) const {
    const std::string s = n.attribute("name").value();
    if (s.empty()) fail(n, "element has no name attribute");
    return s;
  }

  // ------------------------------------------------------------ functions
  FunctionPtr function(const pugi::xml_node& n) const {
    const std::string t = n.name();
    try {
      if (t == "Constant") return std::make_shared<ConstantFunction>(number(n, "value"));
      if (t == "LinearFunction") {
        const auto c = numbers(n.child("coefficients"));
        if (c.size() != 2) fail(n, "LinearFunction needs 2 coefficients (slope intercept)");
        return std::make_shared<LinearFunction>(c[0], c[1]);
      }
      if (t == "SimmSpline" || t == "NaturalCubicSpline" || t == "PiecewiseLinearFunction") {
        auto x = numbers(n.child("x"));
        auto y = numbers(n.child("y"));
        if (t == "SimmSpline") return std::make_shared<SimmSpline>(std::move(x), std::move(y));
        if (t == "NaturalCubicSpline") return std::make_shared<NaturalCubicSpline>(std::move(x), std::move(y));
        return std::make_shared<PiecewiseLinearFunction>(std::move(x), std::move(y));
      }
      if (t == "PolynomialFunction") {
        auto c = numbers(n.child("coefficients"));
        if (c.empty()) fail(n, "PolynomialFunction needs coefficients");
        return std::make_shared<PolynomialFunction>(std::move(c));
      }
      if (t == "MultiplierFunction") {
        const pugi::xml_node inner = function_node(n, {"scale"});
        if (!inner) fail(n, "MultiplierFunction has no inner function");
        return std::make_shared<MultiplierFunction>(function(inner), number(n, "scale", 1.0));
      }
      if (t == "Sine")
        return std::make_shared<SineFunction>(number(n, "amplitude", 1.0), number(n, "omega", 1.0), number(n, "phase", 0.0),
                                              number(n, "offset", 0.0));
    } catch (const InputError& e) {
      fail(n, e.what());
    }
    fail(n,
         "unsupported function type (supported: Constant, LinearFunction, SimmSpline, NaturalCubicSpline, "
         "PiecewiseLinearFunction, PolynomialFunction, MultiplierFunction, Sine)");
  }
  // The function element of a property: its one element child that is not
  // one of the owner's other properties (`others`), possibly wrapped in a
  // <function> element (older layout). Unknown types are errors.
  pugi::xml_node function_node(const pugi::xml_node& owner, std::initializer_list<const char*> others = {}) const {
    for (pugi::xml_node c : owner.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string nm = c.name();
      if (std::any_of(others.begin(), others.end(), [&](const char* o) { return nm == o; })) continue;
      if (kFunctionTypes.count(nm)) return c;
      if (nm == "function") {
        for (pugi::xml_node g : c.children())
          if (g.type() == pugi::node_element) {
            if (kFunctionTypes.count(g.name())) return g;
            fail(g, "unsupported function type");
          }
        return {};
      }
      fail(c,
           "unsupported function type (supported: Constant, LinearFunction, SimmSpline, NaturalCubicSpline, "
           "PiecewiseLinearFunction, PolynomialFunction, MultiplierFunction, Sine)");
    }
    return {};
  }

  // --------------------------------------------------------------- frames
  static std::string normalize(const std::string& owner, const std::string& rel) {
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
  // Body index and the frame's pose in that body.
  std::pair<int, Transform> resolve_frame(const std::string& path, const pugi::xml_node& where, int depth = 0) const {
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
  void collect_frames(const pugi::xml_node& container, const std::string& owner_path) {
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

  // ---------------------------------------------------------------- model
  void read_model(const pugi::xml_node& m) {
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
    for (const pugi::xml_node& b : objects(m.child("BodySet")))
      read_wrap_objects(b, model_.find_body(b.attribute("name").value()));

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

  void read_wrap_objects(const pugi::xml_node& owner, int body) {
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

  int coordinate_index(const std::string& ref, const pugi::xml_node& where) const {
    const std::string leaf = ref.substr(ref.find_last_of('/') + 1);
    const int c = model_.find_coordinate(leaf);
    if (c < 0) fail(where, "unknown coordinate '" + ref + "'");
    return c;
  }

  void read_joints(const pugi::xml_node& set) {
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

  void set_joint_axes(const pugi::xml_node& jn, Joint& j) {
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
      model_.coordinates[c].motion_type =
          r && tr ? MotionType::Coupled : (tr ? MotionType::Translational : MotionType::Rotational);
    }
  }

  void read_spatial_transform(const pugi::xml_node& jn, Joint& j) {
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

  void read_constraints(const pugi::xml_node& set) {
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
    for (bool progress = true; progress;) {
      progress = false;
      for (std::size_t i = 0; i < pending.size(); ++i) {
        if (done[i]) continue;
        const int src = model_.coordinates[pending[i].c.independent].coupler;
        if (src >= 0 && !done[src]) continue;
        done[i] = true;
        progress = true;
        order_.push_back(static_cast<int>(i));
      }
    }
    for (std::size_t i = 0; i < pending.size(); ++i)
      if (!done[i]) fail(pending[i].node, "coupler constraints form a cycle");
    std::vector<int> new_index(pending.size());
    for (std::size_t k = 0; k < order_.size(); ++k) {
      new_index[order_[k]] = static_cast<int>(k);
      model_.couplers.push_back(pending[order_[k]].c);
    }
    for (Coordinate& c : model_.coordinates)
      if (c.coupler >= 0) c.coupler = new_index[c.coupler];
  }

  void read_forces(const pugi::xml_node& set) {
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

  Muscle read_muscle(const pugi::xml_node& f) {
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
    if (m.pennation_angle_at_optimal < 0 || m.pennation_angle_at_optimal >= M_PI / 2)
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
        m.active_force_length = std::make_shared<FunctionActiveForceLength>(delp_generic_active_force_length_function(),
                                                                            "Delp 1990 generic (default)");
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

  PathPoint read_path_point(const pugi::xml_node& pn) {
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

  void finish_warnings() {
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

  const std::string& text_;
  std::string label_;
  std::vector<std::size_t> newlines_;
  pugi::xml_document doc_;
  Model model_;
  std::map<std::string, int> body_paths_;
  std::map<std::string, FrameDef> frames_;
  std::map<std::string, int> skipped_;
  std::vector<int> order_;
};

}  // namespace

Model read_osim_string(const std::string& xml, const std::string& label) { return Reader(xml, label).read(); }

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
