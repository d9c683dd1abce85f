// Developer tool: writes models/seated_trunk_hip.osim, the project's seated
// trunk-hip model, from
//   - Lambrecht et al. 2009's Table 1 (muscle parameters, written below),
//   - numbers read from the public OpenSim models in ../shared/reference/models
//     (facts only: attachment coordinates, joint centres, segment inertias):
//       gait2392 (Delp et al. 1990 lower limb; Anderson & Pandy 1999 pelvis),
//       Model_Pose2Sim_muscles_flex (Beaucage-Gauvreau et al. 2019, from
//       Raabe & Chaudhari 2016 and Christophy et al. 2012; arms from Holzbaur
//       et al. 2005 via Rajagopal et al. 2016).
// Every choice is listed in models/seated_trunk_hip.md. It builds the Model in memory and writes
// it with the project's .osim writer (io/osim_writer.hpp), so the file says exactly what the
// reader reads back. The model file is committed; nothing at run time needs ../shared.
//
//   build/make_seated_model ../shared/reference/models models/seated_trunk_hip.osim
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include <trunkfes/geometry/muscle_geometry.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/osim_writer.hpp>
#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/posture/posture.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/lambrecht_table1.hpp>

using namespace trunkfes;

namespace {

// The reference study's muscle parameters (Lambrecht et al. 2009, Table 1; include/trunkfes/study/lambrecht_table1.hpp).
using MuscleParameters = SegmentParameters;

// White & Panjabi representative ranges per level (flexion+extension, lateral bend one side,
// axial rotation one side), degrees; coupling ratio = range / range at L5-S1.
struct Level {
  const char* joint;   // our joint name
  const char* parent;  // our bodies
  const char* child;
  const char* source;  // Pose2Sim joint with the same level
  double flexion, lateral, axial;
};
const Level kLevels[] = {
    {"L5_S1", "pelvis", "lumbar5", "L5_S1_IVDjnt", 17, 3, 1},   {"L4_L5", "lumbar5", "lumbar4", "L4_L5_IVDjnt", 16, 6, 2},
    {"L3_L4", "lumbar4", "lumbar3", "L3_L4_IVDjnt", 15, 8, 2},  {"L2_L3", "lumbar3", "lumbar2", "L2_L3_IVD_jnt", 14, 6, 2},
    {"L1_L2", "lumbar2", "lumbar1", "L1_L2_IVD_jnt", 12, 6, 2}, {"T12_L1", "lumbar1", "thorax", "L1_T12_IVD_jnt", 12, 8, 2},
};

// Wrap cylinders of the gluteus maximus and iliopsoas (the reference study's model; designed here, see
// models/seated_trunk_hip.md): right side, centre relative to the hip centre in the body's frame
// (pelvis: x anterior, y up, z right; femur: its own frame, origin at the hip centre), axis along z
// (mediolateral), radius and length (m), and the side the path goes round. The left side is the
// mirror image.
struct WrapCylinderSpec {
  const char* name;
  const char* body;  // "pelvis" or "femur"
  Vec3 centre;
  double radius, length;
  const char* quadrant;
};
const WrapCylinderSpec kHipWraps[] = {
    // femoral neck and greater trochanter, with the deep gluteals over them: G1 (lateral part)
    {"glut_max_femoral_neck", "femur", {-0.010, 0.0, 0.040}, 0.030, 0.12, "-x"},
    // posterior ilium and acetabular rim under the gluteus medius and piriformis: G2 (central part)
    {"glut_max_ilium", "pelvis", {-0.030, 0.0, 0.0}, 0.030, 0.12, "-x"},
    // ischial tuberosity: G3 (medial part) runs beneath it in flexion
    {"glut_max_ischium", "pelvis", {-0.030, -0.030, 0.0}, 0.035, 0.12, "-y"},
    // femoral head and capsule: the iliopsoas tendon passes in front of it
    {"iliopsoas_femoral_head", "pelvis", {0.0, 0.0, 0.0}, 0.027, 0.08, "+x"},
};
// Which muscle goes over which (the segment from path point 2 to 3, the one that crosses the hip).
const std::pair<const char*, const char*> kHipWrapUse[] = {{"G1", "glut_max_femoral_neck"},
                                                           {"G2", "glut_max_ilium"},
                                                           {"G3", "glut_max_ischium"},
                                                           {"IL", "iliopsoas_femoral_head"},
                                                           {"PM", "iliopsoas_femoral_head"}};

// How far the ES line lies behind the Fmax-weighted mean attachment points of its fascicles (m).
constexpr double kErectorSpinaeBellyOffset = 0.010;

constexpr double kFemurAngleDeg = 64.0;  // The reference study: femurs fixed at 64 deg (hip flexion = femur angle + pelvic pitch)
constexpr double kKneeFlexionDeg = 64.0;

// --------------------------------------------------------- source geometry
struct Source {
  Model model;
  KinematicsWorkspace kin;
  Transform pose(const std::string& body) const {
    const int b = model.find_body(body);
    if (b < 0) throw std::runtime_error(model.source_file + ": no body " + body);
    return kin.body_in_ground[b];
  }
  // A point given in source body `from`, expressed in source body `to` (at the source pose).
  Vec3 express(const std::string& from, const Vec3& x, const std::string& to) const {
    return pose(to).inverse().apply(pose(from).apply(x));
  }
  const Muscle& muscle(const std::string& name) const {
    const int m = model.find_muscle(name);
    if (m < 0) throw std::runtime_error(model.source_file + ": no muscle " + name);
    return model.muscles[m];
  }
};

Source load(const std::string& path, const std::vector<std::pair<std::string, double>>& pose_deg) {
  Source s{read_osim_file(path), {}};
  s.kin = make_kinematics_workspace(s.model);
  std::vector<std::pair<int, double>> values;
  values.reserve(s.model.coordinates.size());
  for (const auto& [c, v] : pose_deg) values.emplace_back(s.model.find_coordinate(c), v * kDeg);
  for (std::size_t c = 0; c < s.model.coordinates.size(); ++c)
    if (s.model.coordinates[c].coupler < 0) {
      bool set = false;
      for (const auto& [k, v] : values) set |= k == static_cast<int>(c);
      if (!set) values.emplace_back(static_cast<int>(c), 0.0);  // neutral: every angle 0
    }
  set_coordinates(s.model, s.kin, values);
  compute_kinematics(s.model, s.kin, KinematicsLevel::Poses);
  return s;
}

// ------------------------------------------------------- the model, built
// Numbers as the model file holds them: no -0 and no round-off dust (|v| < 1e-15 is 0).
double clean(double v) { return std::abs(v) < 1e-15 ? 0.0 : v; }
Vec3 clean(const Vec3& v) { return {clean(v.x()), clean(v.y()), clean(v.z())}; }
Transform clean(Transform X) {
  X.p = clean(X.p);  // the writer cleans the orientation angles it computes from X.R
  return X;
}
std::vector<double> clean(std::vector<double> v) {
  for (double& x : v) x = clean(x);
  return v;
}

int body_index(const Model& m, const std::string& name) {
  const int b = m.find_body(name);
  if (b < 0) throw std::runtime_error("no body " + name + " (yet) in the seated model");
  return b;
}
int coordinate_index(const Model& m, const std::string& name) {
  const int c = m.find_coordinate(name);
  if (c < 0) throw std::runtime_error("no coordinate " + name + " (yet) in the seated model");
  return c;
}

FunctionPtr spline(const std::vector<double>& x, const std::vector<double>& y) {
  return std::make_shared<SimmSpline>(clean(x), clean(y));
}
// The mirror image g(-x) of a spline, as a spline of the negated coordinate.
FunctionPtr mirrored_spline(const Function& f, double y_sign = 1.0) {
  const auto* s = dynamic_cast<const SimmSpline*>(&f);
  if (!s) throw std::runtime_error("expected a SimmSpline to mirror");
  std::vector<double> x(s->x().rbegin(), s->x().rend()), y(s->y().rbegin(), s->y().rend());
  for (double& v : x) v = -v;
  for (double& v : y) v *= y_sign;
  return spline(x, y);
}

// Reflection in the sagittal plane (z -> -z): the left side is the mirror image of the right,
// so the model is exactly symmetric (the reference study: one side of the posture grid suffices).
const Mat3 kMirror = Eigen::Vector3d(1, 1, -1).asDiagonal();
Vec3 mirror(const Vec3& v) { return kMirror * v; }
Transform mirror(const Transform& X) { return {kMirror * X.R * kMirror, kMirror * X.p}; }
std::array<double, 6> mirror_inertia(std::array<double, 6> I) {
  I[4] = -I[4];  // Ixz
  I[5] = -I[5];  // Iyz
  return I;
}
std::string left(std::string name) {
  if (name.size() > 2 && name.compare(name.size() - 2, 2, "_r") == 0) name[name.size() - 1] = 'l';
  return name;
}

struct Coord {
  std::string name;
  double default_rad, lo_rad, hi_rad;
  bool locked;
};

// A CustomJoint's six axes: rotation (axis, coordinate or "") x3, translation x3.
struct Axis {
  Vec3 axis;
  std::string coordinate;              // empty: zero displacement
  const Function* mirrored = nullptr;  // translation as a mirrored spline of `coordinate`
};

// A joint whose frames are `parent`'s and `child`'s offset frames X_PF and X_BM; with `axes`, a
// CustomJoint of the coordinates `cs` (added to the model), without, a WeldJoint.
void add_joint(Model& m, const std::string& name, const std::string& parent, const Transform& X_PF, const std::string& child,
               const Transform& X_BM, const std::vector<Coord>& cs = {}, const std::array<Axis, 6>* axes = nullptr) {
  Joint j;
  j.name = name;
  j.type = axes ? "CustomJoint" : "WeldJoint";
  j.parent_body = body_index(m, parent);
  j.child_body = body_index(m, child);
  j.parent_offset = clean(X_PF);
  j.child_offset = clean(X_BM);
  const int index = static_cast<int>(m.joints.size());
  for (const Coord& c : cs) {
    Coordinate co;
    co.name = c.name;
    co.joint = index;
    co.default_value = clean(c.default_rad);
    co.range_min = clean(c.lo_rad);
    co.range_max = clean(c.hi_rad);
    co.locked = c.locked;
    j.coordinates.push_back(static_cast<int>(m.coordinates.size()));
    m.coordinates.push_back(co);
  }
  for (int i = 0; axes && i < 6; ++i) {
    const Axis& a = (*axes)[i];
    TransformAxis& t = i < 3 ? j.rotation[i] : j.translation[i - 3];
    t.axis = clean(a.axis);              // -UnitZ() has -0 components
    if (a.coordinate.empty()) continue;  // unused: zero displacement
    t.coordinate = coordinate_index(m, a.coordinate);
    t.function = a.mirrored ? mirrored_spline(*a.mirrored) : std::make_shared<LinearFunction>(1.0, 0.0);
  }
  m.bodies[j.child_body].parent_joint = index;
  m.joints.push_back(std::move(j));
}

struct BodySpec {
  std::string name;
  double mass;
  Vec3 com;
  std::array<double, 6> inertia;
};

void add_body(Model& m, const BodySpec& b) {
  Body body;
  body.name = b.name;
  body.mass = clean(b.mass);
  body.mass_center = clean(b.com);
  for (std::size_t i = 0; i < 6; ++i) body.inertia[i] = clean(b.inertia[i]);
  m.bodies.push_back(body);
}

BodySpec body_from(const Source& s, const std::string& src, const std::string& name) {
  const Body& b = s.model.bodies[s.model.find_body(src)];
  return {name, b.mass, b.mass_center, b.inertia};
}

Mat3 inertia_matrix(const std::array<double, 6>& I) {
  Mat3 M;
  M << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  return M;
}

// One rigid body from several source bodies at the source pose, in frame `frame`.
BodySpec combine(const Source& s, const std::vector<std::string>& parts, const std::string& frame, const std::string& name) {
  double m = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& p : parts) {
    const Body& b = s.model.bodies[s.model.find_body(p)];
    m += b.mass;
    c += b.mass * s.express(p, b.mass_center, frame);
  }
  c /= m;
  Mat3 I = Mat3::Zero();
  const Mat3 R_fG = s.pose(frame).R.transpose();
  for (const auto& p : parts) {
    const Body& b = s.model.bodies[s.model.find_body(p)];
    const Mat3 R = R_fG * s.pose(p).R;
    const Vec3 d = s.express(p, b.mass_center, frame) - c;
    I += R * inertia_matrix(b.inertia) * R.transpose() + b.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  return {name, m, c, {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}};
}

// ------------------------------------------------------------ muscle paths
struct PointOut {
  std::string body;  // our body
  Vec3 location;
  // Conditional on our knee coordinate (range in our knee-flexion convention) or moving on it.
  bool conditional = false;
  double lo = 0, hi = 0;
  const PathPoint* moving = nullptr;
  bool mirrored = false;  // a left-side copy of a right-side point: z negated
};

// A wrap object on a muscle's path, on the segment between path points `from` and `to` (1-based,
// OpenSim's PathWrap range; -1 -1 is the whole path).
struct WrapUse {
  std::string object;
  int from = -1, to = -1;
};

struct MuscleOut {
  std::string name;  // e.g. ES_r
  const MuscleParameters* p;
  std::vector<PointOut> points;
  std::vector<WrapUse> wraps;
};

// Our body for a source body, and the source body whose frame it uses.
const std::map<std::string, std::string> kLumbarBodyMap = {{"pelvis", "pelvis"},   {"sacrum", "pelvis"},   {"Abdomen", "pelvis"},
                                                           {"lumbar5", "lumbar5"}, {"lumbar4", "lumbar4"}, {"lumbar3", "lumbar3"},
                                                           {"lumbar2", "lumbar2"}, {"lumbar1", "lumbar1"}, {"torso", "thorax"},
                                                           {"humerus_r", "arm_r"}, {"humerus_l", "arm_l"}};
const std::map<std::string, std::string> kOurFrameSource = {
    {"pelvis", "pelvis"},   {"lumbar5", "lumbar5"}, {"lumbar4", "lumbar4"}, {"lumbar3", "lumbar3"}, {"lumbar2", "lumbar2"},
    {"lumbar1", "lumbar1"}, {"thorax", "torso"},    {"arm_r", "humerus_r"}, {"arm_l", "humerus_l"}};

// Fmax-weighted mean, per our body, of the fixed points of the source fascicles on it.
std::map<std::string, Vec3> weighted_points(const Source& s, const std::vector<std::string>& fascicles) {
  std::map<std::string, Vec3> sum;
  std::map<std::string, double> weight;
  for (const auto& f : fascicles) {
    const Muscle& m = s.muscle(f);
    for (const PathPoint& p : m.points) {
      if (p.kind != PathPointKind::Fixed) throw std::runtime_error(f + ": expected fixed path points");
      const std::string src = s.model.bodies[p.body].name;
      const std::string& ours = kLumbarBodyMap.at(src);
      const Vec3 x = s.express(src, p.frame.apply(p.location), kOurFrameSource.at(ours));
      sum[ours] = (sum.count(ours) ? sum[ours] : Vec3::Zero()) + m.max_isometric_force * x;
      weight[ours] += m.max_isometric_force;
    }
  }
  for (auto& [b, v] : sum) v /= weight[b];
  return sum;
}

std::vector<std::string> names_with_prefix(const Source& s, const std::vector<std::string>& prefixes, char side) {
  std::vector<std::string> out;
  for (const Muscle& m : s.model.muscles)
    for (const auto& p : prefixes)
      if (m.name.rfind(p, 0) == 0 && m.name.back() == side) out.push_back(m.name);
  return out;
}

// The line of action of a group: through the Fmax-weighted centroid of the
// fascicle midpoints, along their Fmax-weighted mean unit direction (from the
// lower to the upper attachment), `length` long; ends on `lower` and `upper`.
std::pair<Vec3, Vec3> mean_line(const Source& s, const std::vector<std::string>& fascicles, double length,
                                const std::string& lower, const std::string& upper) {
  Vec3 c = Vec3::Zero(), d = Vec3::Zero();
  double w = 0.0;
  for (const auto& f : fascicles) {
    const Muscle& m = s.muscle(f);
    auto ground = [&](const PathPoint& p) { return s.pose(s.model.bodies[p.body].name).apply(p.frame.apply(p.location)); };
    Vec3 a = ground(m.points.front()), b = ground(m.points.back());
    if (a.y() > b.y()) std::swap(a, b);  // a: the lower attachment
    c += m.max_isometric_force * 0.5 * (a + b);
    d += m.max_isometric_force * (b - a).normalized();
    w += m.max_isometric_force;
  }
  c /= w;
  d.normalize();
  const Vec3 lo = c - 0.5 * length * d, hi = c + 0.5 * length * d;
  auto local = [&](const std::string& ours, const Vec3& x) { return s.pose(kOurFrameSource.at(ours)).inverse().apply(x); };
  return {local(lower, lo), local(upper, hi)};
}

// Lambrecht et al. 2009's Table 1 as printed, Fmax included (its f column holds its own tuning).
// Strengths fitted to other published data are a study setting (the strength profile), applied
// to a loaded model, never written into the file.
const SegmentParameters& params(const std::string& n) {
  for (const auto& p : kLambrechtTable1)
    if (n == p.name) return p;
  throw std::runtime_error("no parameters for " + n);
}

// Heights (ground y at the neutral posture) of the vertebral bodies' middles
// and of the T12 level, from the Pose2Sim joint centres.
struct SpineHeights {
  double L5, L3, L1, T12;
};
SpineHeights spine_heights(const Source& s) {
  auto y = [&](const char* j) {
    const Joint& jt = s.model.joints[s.model.find_joint(j)];
    return s.pose(s.model.bodies[jt.child_body].name).apply(jt.child_offset.p).y();
  };
  return {0.5 * (y("L5_S1_IVDjnt") + y("L4_L5_IVDjnt")), 0.5 * (y("L3_L4_IVDjnt") + y("L2_L3_IVD_jnt")),
          0.5 * (y("L1_L2_IVD_jnt") + y("L1_T12_IVD_jnt")),
          y("L1_T12_IVD_jnt") + 0.5 * (y("L1_T12_IVD_jnt") - y("L1_L2_IVD_jnt"))};
}

// A path through `line` (our body, point in ground at the neutral posture, in
// order) with extra via points on `vias` (our body, height): each is the point
// of the polyline at that height, fixed on that body. Like a wrap over the
// spine, they keep the line at its neutral distance from each joint.
std::vector<PointOut> with_spine_vias(const Source& s, const std::vector<std::pair<std::string, Vec3>>& line,
                                      const std::vector<std::pair<std::string, double>>& vias) {
  auto at_height = [&](double y) {
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const Vec3 &a = line[i].second, &b = line[i + 1].second;
      if ((y - a.y()) * (y - b.y()) <= 0) return Vec3(a + (y - a.y()) / (b.y() - a.y()) * (b - a));
    }
    throw std::runtime_error("via point height outside the line");
  };
  std::vector<std::pair<std::string, Vec3>> all = line;
  for (const auto& [body, y] : vias) all.push_back({body, at_height(y)});
  const bool rising = line.back().second.y() > line.front().second.y();
  std::stable_sort(all.begin(), all.end(), [&](const auto& a, const auto& b) {
    return rising ? a.second.y() < b.second.y() : a.second.y() > b.second.y();
  });
  std::vector<PointOut> out;
  out.reserve(all.size());
  for (const auto& [body, x] : all) out.push_back({body, s.pose(kOurFrameSource.at(body)).inverse().apply(x)});
  return out;
}

// Hip muscles from gait2392 (Delp 1990): pelvis, femur and tibia frames are
// ours. Knee-conditional and knee-moving points are re-expressed on our knee
// coordinate (knee flexion = -knee_angle). Hip-conditional points (iliopsoas
// at the pelvic brim, active only below 45 deg hip flexion) are kept as fixed
// points if active at the nominal seated hip flexion and dropped otherwise.
MuscleOut delp_muscle(const Source& g, const std::string& src, const std::string& ours, char side) {
  MuscleOut out{ours + "_" + side, &params(ours), {}, {}};
  const Muscle& m = g.muscle(src + "_" + side);
  const std::string knee = std::string("knee_angle_") + side;
  const std::string hip = std::string("hip_flexion_") + side;
  for (const PathPoint& p : m.points) {
    PointOut o;
    std::string b = g.model.bodies[p.body].name;
    if (b == "femur_r" || b == "femur_l") b = std::string("femur_") + side;
    if (b == "tibia_r" || b == "tibia_l") b = std::string("tibia_") + side;
    o.body = b;
    o.location = p.frame.apply(p.location);
    if (p.kind == PathPointKind::Conditional) {
      const std::string c = g.model.coordinates[p.coordinate].name;
      if (c == knee) {
        o.conditional = true;
        o.lo = -p.range_max;
        o.hi = -p.range_min;
      } else if (c == hip) {
        const double nominal = kFemurAngleDeg * kDeg;
        if (nominal < p.range_min || nominal > p.range_max) continue;
      } else {
        throw std::runtime_error(src + ": conditional on " + c);
      }
    } else if (p.kind == PathPointKind::Moving) {
      o.moving = &p;
    }
    out.points.push_back(o);
  }
  return out;
}

// The muscle, its path points named NAME-P1.. and its wraps, on the model's bodies, wrap objects
// and `knee_coordinate` (conditional and moving points).
void add_muscle(Model& model, const MuscleOut& m, const std::string& knee_coordinate) {
  Muscle mu;
  mu.name = m.name;
  mu.type = "RigidTendonMuscle";
  const int knee = coordinate_index(model, knee_coordinate);
  int k = 1;
  for (const PointOut& p : m.points) {
    PathPoint pp;
    pp.name = m.name + "-P" + std::to_string(k++);
    pp.body = body_index(model, p.body);
    if (p.moving) {
      pp.kind = PathPointKind::Moving;
      for (int a = 0; a < 3; ++a) {
        if (!p.moving->functions[a]) continue;
        pp.functions[a] = mirrored_spline(*p.moving->functions[a], p.mirrored && a == 2 ? -1.0 : 1.0);
        pp.coordinates[a] = knee;
      }
    } else {
      pp.kind = p.conditional ? PathPointKind::Conditional : PathPointKind::Fixed;
      pp.location = clean(p.location);
      if (p.conditional) {
        pp.coordinate = knee;
        pp.range_min = clean(p.lo);
        pp.range_max = clean(p.hi);
      }
    }
    mu.points.push_back(std::move(pp));
  }
  for (const WrapUse& w : m.wraps) {
    PathWrap pw;
    for (std::size_t i = 0; i < model.wrap_objects.size(); ++i)
      if (model.wrap_objects[i].name == w.object) pw.wrap_object = static_cast<int>(i);
    if (pw.wrap_object < 0) throw std::runtime_error(m.name + ": no wrap object " + w.object);
    pw.range_begin = w.from;
    pw.range_end = w.to;
    mu.wraps.push_back(pw);
  }
  mu.max_isometric_force = clean(m.p->max_isometric_force);
  mu.optimal_fiber_length = clean(m.p->optimal_fiber_length);
  mu.tendon_slack_length = clean(m.p->tendon_slack_length);
  mu.pennation_angle_at_optimal = clean(m.p->pennation_angle_deg * kDeg);
  // Delp (1990) generic active curve; no passive fibre force (the reference study: lumped at the joints).
  const auto* afl = dynamic_cast<const SimmSpline*>(delp_generic_active_force_length_function().get());
  mu.active_force_length =
      std::make_shared<FunctionActiveForceLength>(spline(afl->x(), afl->y()), "RigidTendonMuscle active_force_length_curve");
  model.muscles.push_back(std::move(mu));
}

// ---------------------------------------------------------- the seated model
const char* const kCredits =
    "trunkfes seated trunk-hip model, generated by tools/make_seated_model.cpp; sources and choices: "
    "models/seated_trunk_hip.md. Geometry from Delp et al. 1990 (gait2392, lower limb and hip muscles), Christophy et "
    "al. 2012, Raabe & Chaudhari 2016 and Beaucage-Gauvreau et al. 2019 (lumbar spine, trunk muscles, segment "
    "inertias), Holzbaur et al. 2005 / Rajagopal et al. 2016 (arms); muscle parameters and method from Lambrecht et "
    "al. 2009.";
const char* const kPublications =
    "Lambrecht JM, Audu ML, Triolo RJ, Kirsch RF. Musculoskeletal model of trunk and hips for development of "
    "seated-posture-control neuroprosthesis. J Rehabil Res Dev 2009;46(4):515-28.";

void add_bodies(Model& model, const Source& lum, const Source& gait) {
  Body ground;
  ground.name = "ground";
  model.bodies.push_back(ground);
  // Central segments lie on the sagittal plane: any lateral offset of a source mass centre
  // (lumbar1 has 1.3 mm) and the lateral products of inertia are set to zero (symmetry).
  auto central = [](BodySpec b) {
    b.com.z() = 0.0;
    b.inertia[4] = b.inertia[5] = 0.0;
    return b;
  };
  add_body(model, central(body_from(gait, "pelvis", "pelvis")));
  for (const char* l : {"lumbar5", "lumbar4", "lumbar3", "lumbar2", "lumbar1"}) add_body(model, central(body_from(lum, l, l)));
  add_body(model, central(body_from(lum, "torso", "thorax")));
  add_body(model, central(body_from(lum, "head", "head_neck")));
  // Right-side segments from the sources; left ones are their mirror images.
  const BodySpec arm_r = combine(lum, {"humerus_r", "ulna_r", "radius_r", "hand_r"}, "humerus_r", "arm_r");
  Transform hand_point;  // the hand's mass centre with the forearm forward: the load point
  hand_point.p = lum.express("hand_r", lum.model.bodies[lum.model.find_body("hand_r")].mass_center, "humerus_r");
  for (int s = 0; s < 2; ++s) {
    const BodySpec arm = s == 0 ? arm_r : BodySpec{"arm_l", arm_r.mass, mirror(arm_r.com), mirror_inertia(arm_r.inertia)};
    add_body(model, arm);
    model.frames.push_back({"/bodyset/" + arm.name + "/hand_load_point", body_index(model, arm.name),
                            clean(s == 0 ? hand_point : mirror(hand_point))});
  }
  const Body& pat = lum.model.bodies[lum.model.find_body("patella_r")];
  const std::vector<BodySpec> right_legs = {body_from(gait, "femur_r", "femur_r"),
                                            body_from(gait, "tibia_r", "tibia_r"),
                                            {"patella_r", pat.mass, Vec3::Zero(), pat.inertia}};
  for (int s = 0; s < 2; ++s)
    for (const BodySpec& b : right_legs)
      add_body(model, s == 0 ? b : BodySpec{left(b.name), b.mass, mirror(b.com), mirror_inertia(b.inertia)});
}

void add_wrap_objects(Model& model, const Source& lum, const Source& gait) {
  // Gluteus maximus and iliopsoas wrap cylinders, both sides.
  const Vec3 hip_centre = gait.model.joints[gait.model.find_joint("hip_r")].parent_offset.p;
  for (const WrapCylinderSpec& w : kHipWraps)
    for (int s = 0; s < 2; ++s) {
      const bool pelvis = std::string(w.body) == "pelvis";
      Vec3 centre = w.centre + (pelvis ? hip_centre : Vec3::Zero());
      if (s == 1) centre = mirror(centre);
      WrapObject c;
      c.name = std::string(w.name) + (s == 0 ? "_r" : "_l");
      c.shape = WrapShape::Cylinder;
      c.body = body_index(model, pelvis ? "pelvis" : s == 0 ? "femur_r" : "femur_l");
      c.pose.p = clean(centre);
      c.radius = w.radius;
      c.length = w.length;
      c.quadrant_axis = w.quadrant[1] - 'x';  // x and y quadrants are their own mirror images
      c.quadrant_sign = w.quadrant[0] == '-' ? -1 : 1;
      model.wrap_objects.push_back(c);
    }
  // LD wraps over the chest: the Pose2Sim Chest_r ellipsoid on the torso, and its mirror image.
  auto chest = std::find_if(lum.model.wrap_objects.begin(), lum.model.wrap_objects.end(),
                            [](const WrapObject& o) { return o.name == "Chest_r"; });
  if (chest == lum.model.wrap_objects.end()) throw std::runtime_error("no wrap object Chest_r");
  for (int s = 0; s < 2; ++s) {
    WrapObject e;
    e.name = s == 0 ? "chest_r" : "chest_l";
    e.shape = WrapShape::Ellipsoid;
    e.body = body_index(model, "thorax");
    e.pose = clean(s == 0 ? chest->pose : mirror(chest->pose));
    e.quadrant_axis = 2;
    e.quadrant_sign = (chest->quadrant_sign > 0) == (s == 0) ? 1 : -1;
    e.dimensions = clean(chest->dimensions);
    model.wrap_objects.push_back(e);
  }
}

const Level& kL5S1 = kLevels[0];

void add_joints(Model& model, const Source& lum, const Source& gait) {
  const Vec3 hip_r = gait.model.joints[gait.model.find_joint("hip_r")].parent_offset.p;
  const Vec3 mid_hip(hip_r.x(), hip_r.y(), 0.0);
  Transform X_pelvis_hip;
  X_pelvis_hip.p = mid_hip;
  const Axis x{Vec3::UnitX(), ""}, y{Vec3::UnitY(), ""}, z{Vec3::UnitZ(), ""};
  // Pelvic pitch about the line through both hip centres; anterior pitch positive (about -z).
  const std::array<Axis, 6> pelvis_axes{Axis{-Vec3::UnitZ(), "pelvic_pitch"}, x, y, x, y, z};
  add_joint(model, "seat_pelvis", "ground", Transform{}, "pelvis", X_pelvis_hip,
            {{"pelvic_pitch", 0.0, -45 * kDeg, 45 * kDeg, false}}, &pelvis_axes);
  // Lumbar levels: frames from the Pose2Sim lumbar model, coordinates in the reference study's signs.
  for (const Level& L : kLevels) {
    const Joint& src = lum.model.joints[lum.model.find_joint(L.source)];
    const std::string parent_src = lum.model.bodies[src.parent_body].name;
    // Parent frame re-expressed in our parent body (the sacrum is part of our pelvis).
    Transform X_PF = src.parent_offset;
    X_PF.p = lum.express(parent_src, src.parent_offset.p, kOurFrameSource.at(L.parent));
    // L5-S1 ranges allow the whole posture grid with margin; coupled levels scale with their ratio.
    const std::string j = L.joint;
    const double fr = 15 * kDeg * L.flexion / kL5S1.flexion, lr = 6 * kDeg * L.lateral / kL5S1.lateral,
                 ar = 6 * kDeg * L.axial / kL5S1.axial;
    const std::array<Axis, 6> axes{Axis{-Vec3::UnitZ(), j + "_flexion"},
                                   Axis{Vec3::UnitX(), j + "_lateral_bending"},
                                   Axis{Vec3::UnitY(), j + "_axial_rotation"},
                                   x,
                                   y,
                                   z};
    add_joint(model, j, L.parent, X_PF, L.child, src.child_offset,
              {{j + "_flexion", 0, -fr, fr, false},
               {j + "_lateral_bending", 0, -lr, lr, false},
               {j + "_axial_rotation", 0, -ar, ar, false}},
              &axes);
  }
  const Joint& neck = lum.model.joints[lum.model.find_joint("head_torso")];
  add_joint(model, "neck", "thorax", neck.parent_offset, "head_neck", neck.child_offset);
  const Joint& sh = lum.model.joints[lum.model.find_joint("acromial_r")];
  add_joint(model, "shoulder_r", "thorax", sh.parent_offset, "arm_r", sh.child_offset);
  add_joint(model, "shoulder_l", "thorax", mirror(sh.parent_offset), "arm_l", mirror(sh.child_offset));
  const Joint& hip = gait.model.joints[gait.model.find_joint("hip_r")];
  const Joint& knee = gait.model.joints[gait.model.find_joint("knee_r")];
  // Patella welded to the tibia where gait2392 inserts rectus femoris at the nominal knee angle.
  const PathPoint& ins = gait.muscle("rect_fem_r").points.back();
  Transform X_TP;
  for (int a = 0; a < 3; ++a) X_TP.p[a] = ins.functions[a]->value(-kKneeFlexionDeg * kDeg);
  for (int m = 0; m < 2; ++m) {
    const std::string s = m == 0 ? "r" : "l";
    auto side = [&](const Transform& X) { return m == 0 ? X : mirror(X); };
    Transform X_GF;
    X_GF.p = hip.parent_offset.p - mid_hip;
    // Rotations about z (flexion) are their own mirror image.
    const std::array<Axis, 6> femur_axes{Axis{Vec3::UnitZ(), "femur_angle_" + s}, x, y, x, y, z};
    add_joint(model, "seat_femur_" + s, "ground", side(X_GF), "femur_" + s, side(hip.child_offset),
              {{"femur_angle_" + s, kFemurAngleDeg * kDeg, 0, 120 * kDeg, true}}, &femur_axes);
    const std::array<Axis, 6> knee_axes{Axis{-Vec3::UnitZ(), "knee_flexion_" + s},
                                        y,
                                        x,
                                        Axis{knee.translation[0].axis, "knee_flexion_" + s, knee.translation[0].function.get()},
                                        Axis{knee.translation[1].axis, "knee_flexion_" + s, knee.translation[1].function.get()},
                                        z};
    add_joint(model, "knee_" + s, "femur_" + s, side(knee.parent_offset), "tibia_" + s, side(knee.child_offset),
              {{"knee_flexion_" + s, kKneeFlexionDeg * kDeg, -10 * kDeg, 120 * kDeg, true}}, &knee_axes);
    add_joint(model, "patellar_" + s, "tibia_" + s, side(X_TP), "patella_" + s, Transform{});
  }
}

// The lumbar rhythm: each level above L5-S1 moves as the White & Panjabi ratio of L5-S1's motion.
void add_couplers(Model& model) {
  for (const Level& L : kLevels) {
    if (&L == &kL5S1) continue;
    const struct {
      const char* dof;
      double ratio;
    } dofs[3] = {{"_flexion", L.flexion / kL5S1.flexion},
                 {"_lateral_bending", L.lateral / kL5S1.lateral},
                 {"_axial_rotation", L.axial / kL5S1.axial}};
    for (const auto& d : dofs) {
      CouplerConstraint c;
      c.name = std::string(L.joint) + d.dof + "_rhythm";
      c.independent = coordinate_index(model, std::string("L5_S1") + d.dof);
      c.dependent = coordinate_index(model, std::string(L.joint) + d.dof);
      c.function = std::make_shared<LinearFunction>(clean(d.ratio), 0.0);
      model.coordinates[c.dependent].coupler = static_cast<int>(model.couplers.size());
      model.couplers.push_back(c);
    }
  }
}

// Erector spinae: net line of the fascicles that span pelvis to thorax
// (longissimus thoracis pars thoracis, iliocostalis lumborum pars thoracis),
// through their Fmax-weighted mean points on L4, L3, L2 and thorax, with via
// points on L1 and the thorax at T12 (with_spine_vias). Tuned (see
// models/seated_trunk_hip.md): the origin is the mean of the sacral
// attachments (longissimus to the sacrum) and there is no via point on L5,
// so the line crosses L5-S1 from well below the joint and its moment arm
// falls with flexion, as the reference study's wrap objects made it.
// `es_extension` (m) places its insertion beyond its fascicles' mean insertion (see main).
MuscleOut erector_spinae(const Source& lum, double es_extension) {
  const char side = 'r';
  const std::string s(1, side);
  const SpineHeights h = spine_heights(lum);
  auto ground_of = [&](const std::string& b, const Vec3& x) { return lum.pose(kOurFrameSource.at(b)).apply(x); };
  auto pts = weighted_points(lum, names_with_prefix(lum, {"LTpT_", "IL_R"}, side));
  std::vector<std::string> sacral;  // fascicles whose origin is on the sacrum
  for (const auto& n : names_with_prefix(lum, {"LTpT_", "IL_R"}, side))
    if (lum.model.bodies[lum.muscle(n).points.front().body].name == "sacrum") sacral.push_back(n);
  pts["pelvis"] = weighted_points(lum, sacral).at("pelvis");
  // The line of action runs through the muscle's belly, behind the attachment points on the
  // transverse processes and ribs: the whole line is moved kErectorSpinaeBellyOffset
  // posterior (ground -x at the neutral posture, imaging moment arms).
  std::vector<std::pair<std::string, Vec3>> line;  // ground, neutral posture
  for (const char* b : {"pelvis", "lumbar4", "lumbar3", "lumbar2", "thorax"})
    line.push_back({b, ground_of(b, pts.at(b)) - kErectorSpinaeBellyOffset * Vec3::UnitX()});
  MuscleOut es{"ES_" + s, &params("ES"), with_spine_vias(lum, line, {{"lumbar1", h.L1}, {"thorax", h.T12}}), {}};
  // The insertion: along the mean line beyond T12 (rigid on the thorax), `es_extension` beyond
  // the mean insertion (placed in main: ES's operating point upright).
  const Vec3 t12 = ground_of("thorax", es.points[es.points.size() - 2].location);
  const Vec3 dir = (line.back().second - t12).normalized();
  es.points.back().location = lum.pose("torso").inverse().apply(line.back().second + es_extension * dir);
  return es;
}

// Latissimus dorsi, rectus abdominis, the obliques and quadratus lumborum (right side).
std::vector<MuscleOut> other_trunk_muscles(const Source& lum) {
  const char side = 'r';
  const std::string s(1, side);
  const SpineHeights h = spine_heights(lum);
  auto ground_of = [&](const std::string& b, const Vec3& x) { return lum.pose(kOurFrameSource.at(b)).apply(x); };
  std::vector<MuscleOut> ms;
  // Latissimus dorsi: lateral part from the iliac crest; medial part from
  // the thoracolumbar fascia (pelvis, then via the lumbar spinous
  // processes), both to the humerus over the chest ellipsoid.
  {
    const auto lat = weighted_points(lum, {"LD_Il_" + s});
    ms.push_back(
        {"LD1_" + s, &params("LD1"), {{"pelvis", lat.at("pelvis")}, {"arm_" + s, lat.at("arm_" + s)}}, {WrapUse{"chest_" + s}}});
    MuscleOut med{"LD2_" + s, &params("LD2"), {}, {WrapUse{"chest_" + s}}};
    const auto l5 = weighted_points(lum, {"LD_L5_" + s});
    const Source& L = lum;
    med.points.push_back({"pelvis", L.express("lumbar5", l5.at("lumbar5"), "pelvis")});
    for (const char* lv : {"L3", "L1"}) {
      const auto p = weighted_points(lum, {std::string("LD_") + lv + "_" + s});
      const std::string body = std::string("lumbar") + lv[1];
      med.points.push_back({body, p.at(body)});
    }
    const auto ins = weighted_points(lum, names_with_prefix(lum, {"LD_L"}, side));
    med.points.push_back({"arm_" + s, ins.at("arm_" + s)});
    ms.push_back(med);
  }
  // Rectus abdominis: pubis to the lower ribs, held to the abdominal wall by via points on
  // L5, L3 and L1 at its neutral line (a straight line would bowstring forward in flexion;
  // the Pose2Sim model holds it with its massless Abdomen body, which this model does not have).
  {
    const auto p = weighted_points(lum, {"rect_abd_" + s});
    const std::vector<std::pair<std::string, Vec3>> line = {{"pelvis", ground_of("pelvis", p.at("pelvis"))},
                                                            {"thorax", ground_of("thorax", p.at("thorax"))}};
    ms.push_back(
        {"RA_" + s, &params("RA"), with_spine_vias(lum, line, {{"lumbar5", h.L5}, {"lumbar3", h.L3}, {"lumbar1", h.L1}}), {}});
  }
  // Obliques: the Fmax-weighted mean line of their fascicles, optimal length at neutral.
  for (const char* ob : {"EO", "IO"}) {
    const auto& prm = params(ob);
    const auto [lo, hi] = mean_line(lum, names_with_prefix(lum, {std::string(ob)}, side),
                                    prm.tendon_slack_length + prm.optimal_fiber_length, "pelvis", "thorax");
    ms.push_back({std::string(ob) + "_" + s, &prm, {{"pelvis", lo}, {"thorax", hi}}, {}});
  }
  // Quadratus lumborum: the iliac-crest-to-12th-rib fascicles.
  {
    const auto p = weighted_points(lum, names_with_prefix(lum, {"QL_ant_I_"}, side));
    ms.push_back({"QL_" + s, &params("QL"), {{"pelvis", p.at("pelvis")}, {"thorax", p.at("thorax")}}, {}});
  }
  return ms;
}

// The hip muscles (right side), with the hip wraps on the segment crossing the hip.
std::vector<MuscleOut> hip_muscles(const Source& lum, const Source& gait) {
  const char side = 'r';
  const std::string s(1, side);
  std::vector<MuscleOut> ms;
  // Hip muscles (Delp 1990).
  for (const auto& [src, ours] : std::vector<std::pair<std::string, std::string>>{{"glut_max1", "G1"},
                                                                                  {"glut_max2", "G2"},
                                                                                  {"glut_max3", "G3"},
                                                                                  {"add_mag3", "AM"},
                                                                                  {"semimem", "SM"},
                                                                                  {"semiten", "ST"},
                                                                                  {"bifemlh", "BF"},
                                                                                  {"rect_fem", "RF"},
                                                                                  {"sar", "SA"},
                                                                                  {"iliacus", "IL"}})
    ms.push_back(delp_muscle(gait, src, ours, side));
  // Psoas major: one line from L3 (mean origin of the Pose2Sim L3 fascicles)
  // over the pelvic brim to the lesser trochanter (gait2392 psoas after its lumbar origin).
  {
    MuscleOut pm = delp_muscle(gait, "psoas", "PM", side);
    const auto o = weighted_points(lum, names_with_prefix(lum, {"Ps_L3_"}, side));
    pm.points.front() = {"lumbar3", o.at("lumbar3")};
    ms.push_back(pm);
  }
  // The iliopsoas goes over the femoral head wrap instead of Delp's via point on the front of
  // the femoral neck (which passes in front of the brim point past 100 deg and turns the line
  // into an extensor); then every hip wrap on the segment crossing the hip.
  for (MuscleOut& m : ms) {
    const std::string seg = m.name.substr(0, m.name.size() - 2);
    if (seg == "IL" || seg == "PM") {
      auto first_femoral =
          std::find_if(m.points.begin(), m.points.end(), [&](const PointOut& p) { return p.body == "femur_" + s; });
      if (first_femoral == m.points.end() || first_femoral + 1 == m.points.end())
        throw std::runtime_error(m.name + ": expected two femoral points");
      m.points.erase(first_femoral);
    }
    for (const auto& [muscle, wrap] : kHipWrapUse)
      if (seg == muscle) m.wraps.push_back({std::string(wrap) + "_" + s, 2, 3});
  }
  return ms;
}

// The right side's muscles (the left ones are their mirror images).
std::vector<MuscleOut> right_muscles(const Source& lum, const Source& gait, double es_extension) {
  std::vector<MuscleOut> ms{erector_spinae(lum, es_extension)};
  const std::vector<MuscleOut> trunk = other_trunk_muscles(lum), hip = hip_muscles(lum, gait);
  ms.insert(ms.end(), trunk.begin(), trunk.end());
  ms.insert(ms.end(), hip.begin(), hip.end());
  return ms;
}

void add_muscles(Model& model, const Source& lum, const Source& gait, double es_extension) {
  const std::vector<MuscleOut> ms = right_muscles(lum, gait, es_extension);
  for (const auto& m : ms) add_muscle(model, m, "knee_flexion_r");
  for (MuscleOut m : ms) {  // the left side: mirror images
    m.name = left(m.name);
    for (PointOut& p : m.points) {
      p.body = left(p.body);
      p.location = mirror(p.location);
      p.mirrored = true;
    }
    for (auto& w : m.wraps) w.object = left(w.object);
    add_muscle(model, m, "knee_flexion_l");
  }
}

// The seated model, for a given extension (m) of the ES insertion beyond the mean insertion.
Model seated_model(const Source& lum, const Source& gait, double es_extension) {
  Model model;
  model.name = "seated_trunk_hip";
  model.source_file = "make_seated_model";
  add_bodies(model, lum, gait);
  add_wrap_objects(model, lum, gait);
  add_joints(model, lum, gait);
  add_couplers(model);
  add_muscles(model, lum, gait, es_extension);
  compute_tree_structure(model);  // validates
  return model;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_seated_model REFERENCE_MODELS_DIR OUTPUT.osim\n";
    return 2;
  }
  try {
    const std::string ref = argv[1];
    // Arms hanging along the trunk, elbows at 90 deg, forearms forward.
    const Source lum = load(ref + "/Model_Pose2Sim_muscles_flex.osim", {{"elbow_flex_r", 90}, {"elbow_flex_l", 90}});
    const Source gait = load(ref + "/gait2392_thelen2003muscle.osim", {});
    // Where ES works on its force-length curve. The mean fascicle line is shorter than the reference study's
    // tendon slack length, so the insertion must be placed, and that sets the operating range. It
    // is placed so that, upright, ES has the normalised fibre length its source fascicles have at
    // the source's neutral posture (Fmax-weighted mean, each with its own parameters): the same
    // operating point as the lumbar model the path comes from. One pass to measure, one to place
    // the insertion (the last segment is rigid on the thorax, so moving the insertion along it
    // changes the length by exactly that much).
    const double source_fiber_length = [&] {
      double sum = 0, weight = 0;
      MusclePath fascicle;
      for (const auto& n : names_with_prefix(lum, {"LTpT_", "IL_R"}, 'r')) {
        const int m = lum.model.find_muscle(n);
        compute_path(lum.model, lum.kin, m, fascicle);
        const Muscle& mu = lum.model.muscles[m];
        sum += mu.max_isometric_force * musculotendon_state(mu, fascicle.length).normalized_fiber_length;
        weight += mu.max_isometric_force;
      }
      return sum / weight;
    }();
    // The first pass goes through the file text, so that it measures the model the file holds.
    const Model first = read_osim_string(osim_text(seated_model(lum, gait, 0.0), kCredits, kPublications), "first pass");
    KinematicsWorkspace kin = make_kinematics_workspace(first);
    // The lumbar spine at its neutral posture (every lumbar angle zero), as the source's neutral
    // posture is; the ES line does not cross the hips.
    kin.q = first.default_coordinates();
    compute_kinematics(first, kin, KinematicsLevel::Poses);
    MusclePath path;
    compute_path(first, kin, first.find_muscle("ES_r"), path);
    const auto& es = params("ES");
    // Constant-thickness pennation: fibre l, height l0 sin(alpha0), along the tendon sqrt(l^2 - h^2).
    const double fiber = source_fiber_length * es.optimal_fiber_length,
                 height = es.optimal_fiber_length * std::sin(es.pennation_angle_deg * kDeg);
    const double extension = es.tendon_slack_length + std::sqrt(fiber * fiber - height * height) - path.length;
    std::cout << "ES source fascicles: normalised fibre length " << source_fiber_length << " at neutral\n";
    write_osim_file(seated_model(lum, gait, extension), argv[2], kCredits, kPublications);
    std::cout << "wrote " << argv[2] << "\n";
  } catch (const std::exception& e) {
    std::cerr << "make_seated_model: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
