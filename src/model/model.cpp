#include <trunkfes/model/model.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {
template <class T>
int find_by_name(const std::vector<T>& v, const std::string& n) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i].name == n) return static_cast<int>(i);
  return -1;
}
}  // namespace

int Model::find_body(const std::string& n) const { return find_by_name(bodies, n); }
int Model::find_coordinate(const std::string& n) const { return find_by_name(coordinates, n); }
int Model::find_joint(const std::string& n) const { return find_by_name(joints, n); }
int Model::find_muscle(const std::string& n) const { return find_by_name(muscles, n); }

int Model::find_frame(const std::string& key) const {
  int hit = -1, hits = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].path == key) return static_cast<int>(i);
    const auto slash = frames[i].path.find_last_of('/');
    if (frames[i].path.substr(slash + 1) == key) {
      hit = static_cast<int>(i);
      ++hits;
    }
  }
  return hits == 1 ? hit : -1;
}

double Model::total_mass() const {
  double m = 0.0;
  for (const Body& b : bodies) m += b.mass;
  return m;
}

std::vector<double> Model::default_coordinates() const {
  std::vector<double> q(coordinates.size());
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = coordinates[i].default_value;
  apply_couplers(*this, q);
  return q;
}

std::vector<int> Model::free_coordinates() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i].is_free()) out.push_back(static_cast<int>(i));
  return out;
}

void apply_couplers(const Model& model, std::vector<double>& q) {
  for (const CouplerConstraint& c : model.couplers) q[c.dependent] = c.scale_factor * c.function->value(q[c.independent]);
}

Eigen::MatrixXd coupler_jacobian(const Model& model, const std::vector<double>& q) {
  const auto n = static_cast<Eigen::Index>(model.coordinates.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(n, n);
  // Couplers are in evaluation order, so an independent coordinate that is
  // itself dependent already has its row filled (chain rule).
  for (const CouplerConstraint& c : model.couplers) {
    const double slope = c.scale_factor * c.function->derivative(q[c.independent]);
    C.row(c.dependent) = slope * C.row(c.independent);
  }
  return C;
}

std::vector<std::string> muscle_degeneracies(const Model& model, const Muscle& mu) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i + 1 < mu.points.size(); ++i) {
    const PathPoint &a = mu.points[i], &b = mu.points[i + 1];
    const bool fixed = a.kind != PathPointKind::Moving && b.kind != PathPointKind::Moving;
    if (fixed && a.body == b.body && (a.frame.apply(a.location) - b.frame.apply(b.location)).norm() < 1e-9)
      out.push_back("path points '" + a.name + "' and '" + b.name + "' coincide on body '" + model.bodies[a.body].name + "'");
  }
  bool one_body = !mu.points.empty();
  for (const PathPoint& p : mu.points) one_body = one_body && p.body == mu.points.front().body;
  for (const PathWrap& w : mu.wraps) one_body = one_body && model.wrap_objects[w.wrap_object].body == mu.points.front().body;
  if (one_body)
    out.push_back("every path point is on body '" + model.bodies[mu.points.front().body].name +
                  "': its length never changes, so it has no moment arm about any coordinate");
  if (!(mu.optimal_fiber_length >= 0.002 && mu.optimal_fiber_length <= 1.0))  // sartorius: 0.58 m
    out.push_back("optimal fibre length " + std::to_string(mu.optimal_fiber_length) + " m is outside any muscle's (0.002-1 m)");
  if (!(mu.tendon_slack_length >= 0.0 && mu.tendon_slack_length <= 1.0))
    out.push_back("tendon slack length " + std::to_string(mu.tendon_slack_length) + " m is outside 0-1 m");
  if (!(mu.max_isometric_force > 0.0))
    out.push_back("maximum isometric force " + std::to_string(mu.max_isometric_force) + " N is not positive");
  return out;
}

std::vector<std::string> degenerate_muscle_warnings(const Model& model) {
  std::vector<std::string> out;
  for (const Muscle& mu : model.muscles)
    for (const std::string& why : muscle_degeneracies(model, mu)) out.push_back("muscle '" + mu.name + "': " + why);
  return out;
}

void compute_tree_structure(Model& model) {
  validate(model);  // indices in range, joints in tree order
  model.body_coordinates.assign(model.bodies.size(), {});
  for (const Joint& j : model.joints) {  // tree order: the parent's list is complete
    auto& list = model.body_coordinates[j.child_body];
    list = model.body_coordinates[j.parent_body];
    for (const auto* axes : {&j.rotation, &j.translation})
      for (const TransformAxis& a : *axes)
        if (a.function && a.coordinate >= 0) list.push_back(a.coordinate);
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
}

bool opensim_reads_as_degrees(const Model& model, int k) {
  const Coordinate& c = model.coordinates.at(static_cast<std::size_t>(k));
  if (c.joint < 0) return false;
  const Joint& j = model.joints[static_cast<std::size_t>(c.joint)];
  const auto at = std::find(j.coordinates.begin(), j.coordinates.end(), k);
  if (at == j.coordinates.end() || at - j.coordinates.begin() >= 3) return false;
  return std::any_of(j.rotation.begin(), j.rotation.end(), [&](const TransformAxis& a) {
    const auto* linear = dynamic_cast<const LinearFunction*>(a.function.get());
    return a.coordinate == k && linear && linear->slope() == 1.0;
  });
}

bool coordinate_moves_body(const Model& model, int k, int b) {
  const std::vector<int>& list = model.body_coordinates[static_cast<std::size_t>(b)];
  return std::binary_search(list.begin(), list.end(), k);
}

void validate(const Model& model) {
  auto fail = [&](const std::string& what) { throw InputError(model.source_file + ": " + what); };
  const int nb = static_cast<int>(model.bodies.size());
  const int nq = static_cast<int>(model.coordinates.size());
  if (nb == 0) fail("model has no ground body");
  std::vector<bool> placed(nb, false);
  placed[0] = true;
  std::vector<const Joint*> owner(static_cast<std::size_t>(std::max(nq, 0)), nullptr);  // the joint a coordinate moves
  for (const Joint& j : model.joints) {
    if (j.parent_body < 0 || j.parent_body >= nb || j.child_body <= 0 || j.child_body >= nb)
      fail("joint '" + j.name + "' has an invalid parent or child body");
    if (!placed[j.parent_body]) fail("joint '" + j.name + "' is not in tree order");
    if (placed[j.child_body]) fail("body '" + model.bodies[j.child_body].name + "' is the child of two joints (a closed loop)");
    placed[j.child_body] = true;
    for (const auto* axes : {&j.rotation, &j.translation})
      for (const TransformAxis& a : *axes)
        if (a.coordinate >= nq) {
          fail("joint '" + j.name + "' refers to a missing coordinate");
        } else if (a.coordinate >= 0 && a.function) {
          const Joint*& o = owner[static_cast<std::size_t>(a.coordinate)];
          if (o && o != &j)
            fail("coordinate '" + model.coordinates[a.coordinate].name + "' moves two joints ('" + o->name + "' and '" + j.name +
                 "'): each coordinate belongs to one joint");
          o = &j;
        }
  }
  for (int b = 1; b < nb; ++b)
    if (!placed[b]) fail("body '" + model.bodies[b].name + "' is not connected to ground by any joint");
  for (const CouplerConstraint& c : model.couplers)
    if (c.dependent < 0 || c.dependent >= nq || c.independent < 0 || c.independent >= nq || !c.function)
      fail("coupler constraint '" + c.name + "' is incomplete");
  for (const Muscle& m : model.muscles) {
    if (!(m.max_isometric_force >= 0) || !(m.optimal_fiber_length > 0) || !(m.tendon_slack_length >= 0) ||
        !(m.pennation_angle_at_optimal >= 0 && m.pennation_angle_at_optimal < std::numbers::pi / 2))
      fail("muscle '" + m.name + "' has a non-physical parameter (Fmax >= 0, l0 > 0, lst >= 0, 0 <= alpha < 90 deg)");
    if (m.points.size() < 2) fail("muscle '" + m.name + "' has fewer than two path points");
    for (const PathPoint& p : m.points)
      if (p.body < 0 || p.body >= nb) fail("muscle '" + m.name + "' point '" + p.name + "' has no body");
    for (const PathWrap& w : m.wraps)
      if (w.wrap_object < 0 || w.wrap_object >= static_cast<int>(model.wrap_objects.size()))
        fail("muscle '" + m.name + "' refers to a missing wrap object");
  }
}

}  // namespace trunkfes
