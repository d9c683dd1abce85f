#include <trunkfes/geometry/muscle_geometry.hpp>
#include <trunkfes/model/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace trunkfes {
namespace {

Vec3 point_location_in_body(const PathPoint& p, const std::vector<double>& q) {
  Vec3 loc = p.location;
  if (p.kind == PathPointKind::Moving)
    for (int a = 0; a < 3; ++a)
      if (p.functions[a]) loc[a] = p.functions[a]->value(p.coordinates[a] >= 0 ? q[p.coordinates[a]] : 0.0);
  return p.frame.apply(loc);
}

bool point_active(const PathPoint& p, const std::vector<double>& q) {
  if (p.kind != PathPointKind::Conditional) return true;
  const double v = q[p.coordinate];
  return v >= p.range_min && v <= p.range_max;
}

bool is_wrap_arc(const std::vector<PathNode>& n, std::size_t i) {
  return n[i].wrap_start && i + 1 < n.size() && n[i + 1].wrap == n[i].wrap;
}

double path_length(const std::vector<PathNode>& n) {
  double len = 0.0;
  for (std::size_t i = 0; i + 1 < n.size(); ++i)
    len += is_wrap_arc(n, i) ? n[i].arc_to_next : (n[i + 1].position - n[i].position).norm();
  return len;
}

void remove_wrap_nodes(std::vector<PathNode>& nodes, int wrap) {
  for (std::size_t j = 0; j < nodes.size(); ++j)
    if (nodes[j].wrap == wrap) {
      nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(j), nodes.begin() + static_cast<std::ptrdiff_t>(j) + 2);
      return;
    }
}

// OpenSim GeometryPath::applyWrapObjects semantics: each PathWrap, in order,
// tries every segment of its point range; a segment passing through the
// object wins at once, otherwise the constrained wrap that lengthens the path
// least. With two or more wraps the pass is repeated until the length settles.
// The nodes between which wrap `pw` may act: those of the first and last active path points in
// its range (OpenSim's PathWrap range); false when there are none.
bool wrap_node_range(const Muscle& mu, const PathWrap& pw, const std::vector<double>& q, const MusclePath& path, int& start,
                     int& end) {
  const int npoints = static_cast<int>(mu.points.size());
  const int first = pw.range_begin < 1 ? 0 : std::min(pw.range_begin - 1, npoints - 1);
  const int last = pw.range_end < 1 ? npoints - 1 : std::min(pw.range_end - 1, npoints - 1);
  int smp = -1, emp = -1;
  for (int j = first; j <= last; ++j)
    if (point_active(mu.points[j], q)) {
      smp = j;
      break;
    }
  for (int j = last; j >= first; --j)
    if (point_active(mu.points[j], q)) {
      emp = j;
      break;
    }
  if (smp < 0 || emp < 0) return false;
  start = end = -1;
  for (std::size_t j = 0; j < path.nodes.size(); ++j) {
    if (path.nodes[j].point == smp) start = static_cast<int>(j);
    if (path.nodes[j].point == emp) end = static_cast<int>(j);
  }
  return start >= 0 && end >= 0;
}

// Wrap w's step of a pass: its old contact nodes removed, then its two tangent points inserted on
// the segment where it wraps (the one where wrapping is mandatory, else the one it lengthens
// least). The wrap's state goes into `path`, the pass's status of it into `pass_status`.
void apply_wrap(const Model& model, const KinematicsWorkspace& kin, const Muscle& mu, int w, MusclePath& path,
                WrapStatus& pass_status) {
  pass_status = WrapStatus::NoWrap;
  remove_wrap_nodes(path.nodes, w);
  path.wrap_active[w] = 0;
  path.wrap_status[w] = WrapStatus::NoWrap;
  path.wrap_cut_by_ends[w] = 0;
  path.wrap_direction[w] = 0;
  const PathWrap& pw = mu.wraps[w];
  const WrapObject& wo = model.wrap_objects[pw.wrap_object];
  int start = -1, end = -1;
  if (!wo.active || !wrap_node_range(mu, pw, kin.q, path, start, end)) return;
  const Transform X_GW = kin.body_in_ground[wo.body] * wo.pose;
  const Transform X_WG = X_GW.inverse();
  WrapSegmentResult best;
  int best_at = -1;
  double min_change = std::numeric_limits<double>::infinity();
  for (int pt1 = start; pt1 < end; ++pt1) {
    const PathNode& a = path.nodes[pt1];
    const PathNode& b = path.nodes[pt1 + 1];
    if (a.wrap >= 0 && a.wrap == b.wrap) continue;  // the two contact points of another wrap
    const Vec3 pa = X_WG.apply(a.position), pb = X_WG.apply(b.position);
    const WrapSegmentResult r = wrap_segment(wo, pa, pb);
    pass_status = r.status;
    path.wrap_status[w] = r.status;
    if (r.beyond_ends) path.wrap_cut_by_ends[w] = 1;
    if (r.status == WrapStatus::Mandatory) {
      best = r;
      best_at = pt1;
      break;
    }
    if (r.status == WrapStatus::Wrapped) {
      const double change = (r.tangent1 - pa).norm() + r.arc_length + (pb - r.tangent2).norm() - (pb - pa).norm();
      if (change < min_change) {
        min_change = change;
        best = r;
        best_at = pt1;
      }
    }
  }
  if (best_at < 0) return;
  path.wrap_status[w] = best.status;
  path.wrap_direction[w] = static_cast<signed char>(best.direction);
  PathNode t1, t2;
  t1.position = X_GW.apply(best.tangent1);
  t2.position = X_GW.apply(best.tangent2);
  t1.body = t2.body = wo.body;
  t1.wrap = t2.wrap = w;
  t1.wrap_start = true;
  t1.arc_to_next = best.arc_length;
  path.nodes.insert(path.nodes.begin() + best_at + 1, {t1, t2});
  path.wrap_active[w] = 1;
}

void apply_wraps(const Model& model, const KinematicsWorkspace& kin, const Muscle& mu, MusclePath& path) {
  const int nw = static_cast<int>(mu.wraps.size());
  std::vector<int>& order = path.wrap_order;
  order.resize(static_cast<std::size_t>(nw));
  for (int i = 0; i < nw; ++i) order[i] = i;
  std::vector<WrapStatus>& result = path.wrap_pass_status;
  result.assign(static_cast<std::size_t>(nw), WrapStatus::NoWrap);
  const int max_passes = nw < 2 ? 1 : 8;
  double last_length = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < max_passes; ++pass) {
    for (int ii = 0; ii < nw; ++ii) apply_wrap(model, kin, mu, order[ii], path, result[ii]);
    const double len = path_length(path.nodes);
    if (std::abs(len - last_length) < 1e-12) break;
    last_length = len;
    // OpenSim: if the first object did not wrap and the second had a point
    // inside it, try them the other way round.
    if (pass == 0 && nw > 1 && result[0] == WrapStatus::NoWrap && result[1] == WrapStatus::InsideRadius) {
      std::swap(order[0], order[1]);
      remove_wrap_nodes(path.nodes, order[1]);
      path.wrap_active[order[1]] = 0;
      path.wrap_status[order[1]] = WrapStatus::NoWrap;
    }
  }
}

// Generalized force of a unit path tension: each straight segment pulls its
// end points along its unit vector; wrap contact points ride on the wrap body
// (exact for shortest paths: the envelope theorem).
void analytic_moment_arms(const Model& model, const KinematicsWorkspace& kin, const Muscle& mu, const MusclePath& path,
                          std::vector<PointForce>& forces, std::vector<Vec3>& force, std::vector<double>& dl_dq) {
  std::fill(dl_dq.begin(), dl_dq.end(), 0.0);
  forces.clear();
  const auto& n = path.nodes;
  force.assign(n.size(), Vec3::Zero());  // per path node (workspace storage: no allocation per call)
  for (std::size_t i = 0; i + 1 < n.size(); ++i) {
    if (is_wrap_arc(n, i)) continue;  // rigid with the wrap body
    const Vec3 d = n[i + 1].position - n[i].position;
    const double len = d.norm();
    if (len <= 0.0) continue;
    const Vec3 e = d / len;
    force[i] -= e;
    force[i + 1] += e;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (n[i].point >= 0) {
      const PathPoint& p = mu.points[n[i].point];
      if (p.kind == PathPointKind::Moving) {
        const Mat3 R = kin.body_in_ground[n[i].body].R * p.frame.R;
        for (int ax = 0; ax < 3; ++ax) {
          const int c = p.coordinates[ax];
          if (!p.functions[ax] || c < 0) continue;
          dl_dq[c] += force[i].dot(R.col(ax)) * p.functions[ax]->derivative(kin.q[c]);
        }
      }
    }
    forces.push_back({n[i].body, n[i].position, force[i]});
  }
  // Per body: dl/dq = F . v0 + M . w, with M = sum x x f about the ground origin.
  for (std::size_t i = 0; i < forces.size(); ++i) {
    const int b = forces[i].body;
    if (b <= 0) continue;  // ground does not move; <0 marks a merged entry
    Vec3 F = forces[i].f, M = forces[i].x.cross(forces[i].f);
    for (std::size_t j = i + 1; j < forces.size(); ++j)
      if (forces[j].body == b) {
        F += forces[j].f;
        M += forces[j].x.cross(forces[j].f);
        forces[j].body = -1;
      }
    const CoordinateJacobian& J = kin.coordinate_jacobian;
    for (int k : model.body_coordinates[b]) dl_dq[k] += M.dot(J.col(k).head<3>()) + F.dot(J.col(k).tail<3>());
  }
}

}  // namespace

MuscleGeometryWorkspace make_muscle_geometry_workspace(const Model& model) {
  MuscleGeometryWorkspace d;
  d.length.assign(model.muscles.size(), 0.0);
  d.moment_arm =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(model.muscles.size()), static_cast<Eigen::Index>(model.coordinates.size()));
  d.paths.resize(model.muscles.size());
  for (std::size_t m = 0; m < model.muscles.size(); ++m) {  // the most nodes a path can have: no allocation per pose
    const Muscle& mu = model.muscles[m];
    d.paths[m].nodes.reserve(mu.points.size() + 2 * mu.wraps.size());
  }
  return d;
}

void compute_path(const Model& model, const KinematicsWorkspace& kin, int muscle, MusclePath& path) {
  if (muscle < 0 || static_cast<std::size_t>(muscle) >= model.muscles.size())
    throw InputError("compute_path: muscle index " + std::to_string(muscle) + " outside the model's " +
                     std::to_string(model.muscles.size()) + " muscles");
  check_kinematics_workspace(model, kin, "compute_path");
  const Muscle& mu = model.muscles[muscle];
  path.nodes.clear();
  path.wrap_active.assign(mu.wraps.size(), 0);
  path.wrap_status.assign(mu.wraps.size(), WrapStatus::NoWrap);
  path.wrap_cut_by_ends.assign(mu.wraps.size(), 0);
  path.wrap_direction.assign(mu.wraps.size(), 0);
  for (std::size_t i = 0; i < mu.points.size(); ++i) {
    const PathPoint& p = mu.points[i];
    if (!point_active(p, kin.q)) continue;
    PathNode node;
    node.position = kin.body_in_ground[p.body].apply(point_location_in_body(p, kin.q));
    node.body = p.body;
    node.point = static_cast<int>(i);
    path.nodes.push_back(node);
  }
  if (!mu.wraps.empty() && path.nodes.size() >= 2) apply_wraps(model, kin, mu, path);
  path.length = path_length(path.nodes);
}

namespace {

void check_geometry_workspace(const Model& model, const KinematicsWorkspace& kin, const MuscleGeometryWorkspace& data) {
  check_kinematics_workspace(model, kin, "compute_muscle_geometry");
  if (data.length.size() != model.muscles.size() || data.paths.size() != model.muscles.size() ||
      data.moment_arm.rows() != static_cast<Eigen::Index>(model.muscles.size()) ||
      data.moment_arm.cols() != static_cast<Eigen::Index>(model.coordinates.size()))
    throw InputError("compute_muscle_geometry: the muscle geometry workspace was not made for this model (model '" + model.name +
                     "': " + std::to_string(model.muscles.size()) + " muscles, " + std::to_string(model.coordinates.size()) +
                     " coordinates; workspace: " + std::to_string(data.length.size()) + " muscles, " +
                     std::to_string(data.moment_arm.cols()) + " coordinates)");
}

void one_muscle_geometry(const Model& model, const KinematicsWorkspace& kin, int m, MuscleGeometryWorkspace& data,
                         bool with_moment_arms) {
  MusclePath& path = data.paths[static_cast<std::size_t>(m)];
  compute_path(model, kin, m, path);
  data.length[static_cast<std::size_t>(m)] = path.length;
  if (!with_moment_arms) return;
  // Accumulated in a contiguous row (the matrix is column-major), then negated: r = -dl/dq.
  data.length_gradient.resize(model.coordinates.size());
  analytic_moment_arms(model, kin, model.muscles[static_cast<std::size_t>(m)], path, data.forces, data.node_forces,
                       data.length_gradient);
  for (std::size_t c = 0; c < data.length_gradient.size(); ++c)
    data.moment_arm(m, static_cast<Eigen::Index>(c)) = -data.length_gradient[c];
}

}  // namespace

void compute_muscle_geometry(const Model& model, const KinematicsWorkspace& kin, MuscleGeometryWorkspace& data,
                             GeometryLevel level) {
  check_geometry_workspace(model, kin, data);
  for (int m = 0; m < static_cast<int>(model.muscles.size()); ++m)
    one_muscle_geometry(model, kin, m, data, level == GeometryLevel::LengthsAndMomentArms);
}

void compute_muscle_geometry(const Model& model, const KinematicsWorkspace& kin, std::span<const int> muscles,
                             MuscleGeometryWorkspace& data, GeometryLevel level) {
  check_geometry_workspace(model, kin, data);
  for (const int m : muscles) {
    if (m < 0 || m >= static_cast<int>(model.muscles.size()))
      throw InputError("compute_muscle_geometry: muscle index " + std::to_string(m) + " outside model '" + model.name + "' (" +
                       std::to_string(model.muscles.size()) + " muscles)");
    one_muscle_geometry(model, kin, m, data, level == GeometryLevel::LengthsAndMomentArms);
  }
}

}  // namespace trunkfes
