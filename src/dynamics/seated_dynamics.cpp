// The seated model on Simbody (seated_dynamics.hpp), through simbody_tree.hpp.
#include <trunkfes/dynamics/seated_dynamics.hpp>

#include <algorithm>
#include <cmath>

#include <trunkfes/model/error.hpp>
#include <trunkfes/statics/statics.hpp>
#include "simbody_tree.hpp"

namespace trunkfes {
namespace {

simbody::Transform34 transform34(const Transform& X) {
  simbody::Transform34 T;
  T.leftCols<3>() = X.R;
  T.col(3) = X.p;
  return T;
}

// One of the model's functions with its second derivative: 0 for the linear and constant ones
// (every joint axis and coupler of the built-in model), else a central difference of the exact
// first derivative (the model's functions give no second derivative).
class ModelFunction final : public simbody::AxisFunction {
 public:
  explicit ModelFunction(FunctionPtr f)
      : f_(std::move(f)), linear_(f_->type_name() == "LinearFunction" || f_->type_name() == "Constant") {}
  double value(double x) const override { return f_->value(x); }
  double derivative(double x, int order) const override {
    if (order == 1) return f_->derivative(x);
    if (linear_) return 0.0;
    const double h = 1e-6 * std::max(1.0, std::abs(x));
    return (f_->derivative(x + h) - f_->derivative(x - h)) / (2.0 * h);
  }

 private:
  FunctionPtr f_;
  bool linear_;
};

}  // namespace

struct SeatedDynamics::Impl {
  const Model& model;
  SeatedSetup setup;
  Case c;
  DynamicsSettings settings;
  std::vector<int> dof_coordinate;  // per DOF: the free coordinate it moves ...
  std::vector<double> dof_weight;   // ... and its weight (the DOF angle is weight x the coordinate)
  std::vector<int> moving;          // the coordinates Simbody integrates: the DOFs' and those coupled to them
  std::vector<int> mobility;        // per model coordinate: its index in Simbody's q and u, or -1 (held)
  std::vector<int> simbody_body;    // per model body: its Simbody body (BodySpec index), or -1 (fixed to the seat)
  std::vector<double> base_q;       // the nominal seated coordinates (the held ones stay there)
  std::vector<int> case_muscles;    // the case's muscles and their channels
  std::vector<int> muscle_channel;
  Vec3 gravity = Vec3::Zero();  // the seat's, ground frame (m/s^2)
  std::unique_ptr<simbody::Tree> tree;
  double accuracy_started = 0.0;
  bool started = false;

  // Inputs of the current step: excitations and the activations they start from (at step_start).
  Eigen::VectorXd excitation, activation_start;
  double step_start = 0.0;
  Vec3 seat_acceleration = Vec3::Zero();

  // Scratch of the force evaluation (one object per thread).
  mutable PoseWorkspace pose;
  mutable Eigen::VectorXd Q;
  mutable std::vector<double> q_now;

  Impl(const Model& m, const SeatedSetup& s, const Case& cs, const DynamicsSettings& ds)
      : model(m), setup(s), c(cs), settings(ds), pose(make_pose_workspace(m)) {}

  void resolve_dofs();
  void build_tree();
  simbody::BodySpec body_spec(const Joint& j, const std::vector<int>& body_index, const KinematicsWorkspace& base,
                              std::vector<int>& own) const;
  void coordinates_of(const Eigen::VectorXd& mobility_q, std::vector<double>& q) const;
  Eigen::VectorXd activation_at(double t) const;
  void applied_forces(const std::vector<double>& q, const Eigen::VectorXd* u, const Eigen::VectorXd& activation,
                      Eigen::VectorXd& out) const;
  double potential(const std::vector<double>& q) const;
  Eigen::MatrixXd coupling(const std::vector<double>& q) const;
};

void SeatedDynamics::Impl::resolve_dofs() {
  for (const EquilibriumDof& d : setup.dofs) {
    const auto& terms = d.direction.terms;
    if (terms.size() != 1 || terms[0].second == 0.0 || !model.coordinates[static_cast<std::size_t>(terms[0].first)].is_free())
      throw InputError(model.source_file + ": equilibrium DOF '" + d.name +
                       "': the simulation needs each equilibrium DOF to move one free coordinate");
    dof_coordinate.push_back(terms[0].first);
    dof_weight.push_back(terms[0].second);
  }
  // The DOFs' coordinates and every coordinate a coupler drives from a moving one.
  std::vector<bool> is_moving(model.coordinates.size(), false);
  for (int k : dof_coordinate) is_moving[static_cast<std::size_t>(k)] = true;
  for (bool changed = true; changed;) {
    changed = false;
    for (const CouplerConstraint& cp : model.couplers)
      if (is_moving[static_cast<std::size_t>(cp.independent)] && !is_moving[static_cast<std::size_t>(cp.dependent)])
        changed = is_moving[static_cast<std::size_t>(cp.dependent)] = true;
  }
  for (std::size_t k = 0; k < is_moving.size(); ++k)
    if (is_moving[k]) moving.push_back(static_cast<int>(k));
  for (int k : moving)
    if (coordinate_moves_body(model, k, setup.seat_body))
      throw InputError(model.source_file + ": the seat body moves with coordinate '" +
                       model.coordinates[static_cast<std::size_t>(k)].name + "': the simulation needs it fixed");
}

// The Simbody body of joint j's child: a FunctionBased mobilizer over the joint's moving
// coordinates (`own`, in the joint's order), or welded where the held coordinates put it.
simbody::BodySpec SeatedDynamics::Impl::body_spec(const Joint& j, const std::vector<int>& body_index,
                                                  const KinematicsWorkspace& base, std::vector<int>& own) const {
  const Body& b = model.bodies[static_cast<std::size_t>(j.child_body)];
  simbody::BodySpec spec;
  spec.mass = b.mass;
  spec.mass_center = b.mass_center;
  spec.inertia = b.inertia;
  // A parent the DOFs do not move stays where the seated configuration puts it: on ground.
  spec.parent = body_index[static_cast<std::size_t>(j.parent_body)];
  const Transform X_PF = spec.parent >= 0 ? j.parent_offset : base.body_in_ground[j.parent_body] * j.parent_offset;
  spec.body_frame = transform34(j.child_offset);
  own.clear();
  for (int k : j.coordinates)
    if (std::find(moving.begin(), moving.end(), k) != moving.end()) own.push_back(k);
  spec.coordinates = static_cast<int>(own.size());
  if (own.empty()) {  // welded: X_FM from the nominal kinematics
    const Transform X_GF = base.body_in_ground[j.parent_body] * j.parent_offset;
    const Transform X_GM = base.body_in_ground[j.child_body] * j.child_offset;
    spec.parent_frame = transform34(X_PF * (X_GF.inverse() * X_GM));
    return spec;
  }
  spec.parent_frame = transform34(X_PF);
  int n = 0;
  for (const auto* set : {&j.rotation, &j.translation})
    for (const TransformAxis& a : *set) {
      simbody::SpatialAxis& s = spec.axes[static_cast<std::size_t>(n++)];
      s.axis = a.axis;
      const auto at = std::find(own.begin(), own.end(), a.coordinate);
      if (!a.function) continue;  // unused: a zero constant
      if (at != own.end()) {
        s.coordinate = static_cast<int>(at - own.begin());
        s.function = std::make_shared<ModelFunction>(a.function);
      } else {  // a constant, or a held coordinate's value
        s.constant = a.function->value(a.coordinate >= 0 ? base_q[static_cast<std::size_t>(a.coordinate)] : 0.0);
      }
    }
  return spec;
}

void SeatedDynamics::Impl::build_tree() {
  base_q = setup.configuration.base;
  KinematicsWorkspace& base = pose.kin;
  base.q = base_q;
  compute_kinematics(model, base, KinematicsLevel::Poses);
  std::vector<simbody::BodySpec> bodies;
  std::vector<int> body_index(model.bodies.size(), -1);
  std::vector<std::pair<int, int>> where(model.coordinates.size(), {-1, -1});  // (BodySpec, q within it)
  std::vector<int> own;
  for (const Joint& j : model.joints) {
    bool moves = false;
    for (int k : model.body_coordinates[static_cast<std::size_t>(j.child_body)])
      moves |= std::find(moving.begin(), moving.end(), k) != moving.end();
    if (!moves) continue;  // fixed to the seat: no dynamics of its own
    bodies.push_back(body_spec(j, body_index, base, own));
    const int index = static_cast<int>(bodies.size()) - 1;
    body_index[static_cast<std::size_t>(j.child_body)] = index;
    for (std::size_t i = 0; i < own.size(); ++i) where[static_cast<std::size_t>(own[i])] = {index, static_cast<int>(i)};
  }
  std::vector<simbody::CouplerSpec> couplers;
  for (const CouplerConstraint& cp : model.couplers) {
    const auto& [db, dq] = where[static_cast<std::size_t>(cp.dependent)];
    const auto& [ib, iq] = where[static_cast<std::size_t>(cp.independent)];
    if (db < 0) continue;
    couplers.push_back({db, dq, ib, iq, std::make_shared<ModelFunction>(cp.function), cp.scale_factor});
  }
  tree = std::make_unique<simbody::Tree>(
      bodies, couplers,
      [this](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& u, Eigen::VectorXd& force) {
        coordinates_of(q, q_now);
        applied_forces(q_now, &u, activation_at(t), Q);
        force.setZero(u.size());
        for (int k : moving) force[mobility[static_cast<std::size_t>(k)]] = Q[k];
      },
      [this](const Eigen::VectorXd& q) {
        coordinates_of(q, q_now);
        return potential(q_now);
      });
  simbody_body = body_index;
  mobility.assign(model.coordinates.size(), -1);
  for (int k : moving) {
    const auto& [b, i] = where[static_cast<std::size_t>(k)];
    mobility[static_cast<std::size_t>(k)] = tree->mobility_index(b, i);
  }
}

void SeatedDynamics::Impl::coordinates_of(const Eigen::VectorXd& mobility_q, std::vector<double>& q) const {
  q = base_q;
  for (int k : moving) q[static_cast<std::size_t>(k)] = mobility_q[mobility[static_cast<std::size_t>(k)]];
}

Eigen::VectorXd SeatedDynamics::Impl::activation_at(double t) const {
  // da/dt = (u - a) / tau with u constant through the step: exact.
  Eigen::VectorXd a = activation_start;
  const double dt = std::max(0.0, t - step_start);
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double u = excitation[k];
    const double tau = u > activation_start[k] ? settings.activation_time : settings.deactivation_time;
    a[k] = u + (activation_start[k] - u) * std::exp(-dt / tau);
  }
  return a;
}

// Generalized forces on every model coordinate (joint level) at q: gravity (the seat's, less
// the seat's acceleration), the case's muscles at `activation`, the DOFs' passive moments and
// damping (with speeds `u`, mobility order; none when null). With tissue-carried levels, only
// the DOF coordinates keep theirs.
void SeatedDynamics::Impl::applied_forces(const std::vector<double>& q, const Eigen::VectorXd* u,
                                          const Eigen::VectorXd& activation, Eigen::VectorXd& out) const {
  const auto nq = static_cast<Eigen::Index>(model.coordinates.size());
  pose.kin.q = q;
  pose.gravity = gravity - seat_acceleration;  // d'Alembert: the seat's acceleration as a uniform field
  evaluate_pose_joint_level(model, pose);
  out = pose.gravity_joint_level;
  if (settings.muscles)
    for (std::size_t n = 0; n < case_muscles.size(); ++n) {
      const int i = case_muscles[n];
      const MusculotendonState st = musculotendon_state(model.muscles[static_cast<std::size_t>(i)], pose.geometry.length[i]);
      const double force = activation[muscle_channel[n]] * setup.subject.stimulated_force_factor * st.max_active_force;
      out += pose.geometry.moment_arm.row(i).transpose() * force;
    }
  for (std::size_t j = 0; j < setup.dofs.size(); ++j) {
    const int k = dof_coordinate[j];
    const double w = dof_weight[j];
    // A moment M about the DOF angle w q is the generalized force w M on q.
    double moment = dof_passive_moment(setup, setup.dofs[j], q);
    if (u) moment -= settings.dof_damping * w * (*u)[mobility[static_cast<std::size_t>(k)]];
    out[k] += w * moment;
  }
  if (settings.coupled_levels == CoupledLevels::Tissue) {
    // The coupled levels' static loads are the tissue's: only the DOFs' joint-level loads remain.
    Eigen::VectorXd kept = Eigen::VectorXd::Zero(nq);
    for (int k : dof_coordinate) kept[k] = out[k];
    out = kept;
  }
}

double SeatedDynamics::Impl::potential(const std::vector<double>& q) const {
  KinematicsWorkspace& kin = pose.kin;
  kin.q = q;
  compute_kinematics(model, kin, KinematicsLevel::Poses);
  double v = 0.0;
  const Vec3 g = gravity - seat_acceleration;
  for (std::size_t b = 1; b < model.bodies.size(); ++b)
    v -= model.bodies[b].mass * g.dot(kin.body_in_ground[b].apply(model.bodies[b].mass_center));
  const auto& L5 = setup.subject.lumbosacral;
  for (std::size_t j = 0; j < setup.dofs.size(); ++j) {
    const EquilibriumDof& d = setup.dofs[j];
    const double angle = d.direction.of(q);
    switch (d.passive) {
      case PassiveModel::None:
        break;
      case PassiveModel::Hip: {
        // The hip angle's weight on the DOF's coordinate: d(hip flexion)/d(coordinate).
        double w = 0.0;
        for (const auto& [k, wk] : d.hip_flexion.terms)
          if (k == dof_coordinate[j]) w += wk;
        if (w != 0.0) v += setup.subject.hip.energy(d.hip_flexion.of(q), d.knee_flexion.of(q)) * dof_weight[j] / w;
        break;
      }
      case PassiveModel::LumbosacralFlexion:
        v += L5.flexion.energy(angle);
        break;
      case PassiveModel::LumbosacralLateralBend:
        v += L5.lateral_bend.energy(angle);
        break;
      case PassiveModel::LumbosacralAxialTwist:
        v += L5.axial_twist.energy(angle);
        break;
    }
  }
  return v;
}

// d(moving coordinate)/d(DOF angle): rows Simbody's mobilities, columns the DOFs.
Eigen::MatrixXd SeatedDynamics::Impl::coupling(const std::vector<double>& q) const {
  const Eigen::MatrixXd C = coupler_jacobian(model, q);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(tree->mobilities(), static_cast<Eigen::Index>(dof_coordinate.size()));
  for (int k : moving)
    for (std::size_t j = 0; j < dof_coordinate.size(); ++j)
      out(mobility[static_cast<std::size_t>(k)], static_cast<Eigen::Index>(j)) = C(k, dof_coordinate[j]) / dof_weight[j];
  return out;
}

SeatedDynamics::SeatedDynamics(const Model& model, const SeatedSetup& setup, const Case& c, const DynamicsSettings& settings)
    : impl_(std::make_unique<Impl>(model, setup, c, settings)) {
  Impl& d = *impl_;
  d.resolve_dofs();
  for (std::size_t ch = 0; ch < c.channels.size(); ++ch)
    for (int m : c.channels[ch].muscles) {
      d.case_muscles.push_back(m);
      d.muscle_channel.push_back(static_cast<int>(ch));
    }
  d.gravity = nominal_seat_gravity(model, setup);
  d.excitation = d.activation_start = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.channels.size()));
  d.build_tree();
}

SeatedDynamics::~SeatedDynamics() = default;

void SeatedDynamics::start_at_posture(double trunk_pitch, double trunk_roll, const Eigen::VectorXd& activation) {
  std::vector<double> q;
  apply_posture(impl_->model, impl_->setup.configuration, trunk_pitch, trunk_roll, q);
  Eigen::VectorXd angle(static_cast<Eigen::Index>(impl_->dof_coordinate.size()));
  for (std::size_t j = 0; j < impl_->dof_coordinate.size(); ++j)
    angle[static_cast<Eigen::Index>(j)] = impl_->dof_weight[j] * q[static_cast<std::size_t>(impl_->dof_coordinate[j])];
  start_at(angle, Eigen::VectorXd::Zero(angle.size()), activation);
}

void SeatedDynamics::start_at(const Eigen::VectorXd& dof_angle, const Eigen::VectorXd& dof_velocity,
                              const Eigen::VectorXd& activation) {
  Impl& d = *impl_;
  std::vector<double> q = d.base_q;
  for (std::size_t j = 0; j < d.dof_coordinate.size(); ++j)
    q[static_cast<std::size_t>(d.dof_coordinate[j])] = dof_angle[static_cast<Eigen::Index>(j)] / d.dof_weight[j];
  apply_couplers(d.model, q);
  Eigen::VectorXd mq = Eigen::VectorXd::Zero(d.tree->mobilities());
  for (int k : d.moving) mq[d.mobility[static_cast<std::size_t>(k)]] = q[static_cast<std::size_t>(k)];
  const Eigen::VectorXd mu = d.coupling(q) * dof_velocity;
  d.step_start = 0.0;
  d.activation_start = activation.size() ? activation : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.c.channels.size()));
  d.excitation = d.activation_start;
  d.tree->start(mq, mu, d.settings.accuracy);
  d.started = true;
}

void SeatedDynamics::advance(double seconds, const DynamicsInput& input) {
  Impl& d = *impl_;
  if (!d.started) throw InputError("SeatedDynamics: start it at a posture first");
  const double t0 = d.tree->time();
  d.activation_start = d.activation_at(t0);
  d.step_start = t0;
  d.excitation = input.excitation.size() ? Eigen::VectorXd(input.excitation.cwiseMax(0.0).cwiseMin(1.0))
                                         : Eigen::VectorXd::Zero(d.activation_start.size());
  d.seat_acceleration = input.seat_acceleration;
  d.tree->advance_to(t0 + seconds, true);
}

double SeatedDynamics::time() const { return impl_->tree->time(); }

const std::vector<double>& SeatedDynamics::coordinates() const {
  impl_->coordinates_of(impl_->tree->q(), impl_->q_now);
  return impl_->q_now;
}

Eigen::VectorXd SeatedDynamics::dof_angle() const {
  const std::vector<double>& q = coordinates();
  Eigen::VectorXd a(static_cast<Eigen::Index>(impl_->dof_coordinate.size()));
  for (std::size_t j = 0; j < impl_->dof_coordinate.size(); ++j)
    a[static_cast<Eigen::Index>(j)] = impl_->dof_weight[j] * q[static_cast<std::size_t>(impl_->dof_coordinate[j])];
  return a;
}

Eigen::VectorXd SeatedDynamics::dof_velocity() const {
  const Impl& d = *impl_;
  const Eigen::VectorXd u = d.tree->u();
  Eigen::VectorXd v(static_cast<Eigen::Index>(d.dof_coordinate.size()));
  for (std::size_t j = 0; j < d.dof_coordinate.size(); ++j)
    v[static_cast<Eigen::Index>(j)] = d.dof_weight[j] * u[d.mobility[static_cast<std::size_t>(d.dof_coordinate[j])]];
  return v;
}

Eigen::VectorXd SeatedDynamics::activation() const { return impl_->activation_at(time()); }

double SeatedDynamics::kinetic_energy() const { return impl_->tree->kinetic_energy(); }

double SeatedDynamics::potential_energy() const { return impl_->potential(coordinates()); }

Eigen::MatrixXd SeatedDynamics::dof_mass_matrix() const {
  const Eigen::MatrixXd C = impl_->coupling(coordinates());
  return C.transpose() * impl_->tree->mass_matrix() * C;
}

Eigen::VectorXd SeatedDynamics::dof_force_at(const Eigen::VectorXd& dof_angle) const {
  const Impl& d = *impl_;
  std::vector<double> q = d.base_q;
  for (std::size_t j = 0; j < d.dof_coordinate.size(); ++j)
    q[static_cast<std::size_t>(d.dof_coordinate[j])] = dof_angle[static_cast<Eigen::Index>(j)] / d.dof_weight[j];
  apply_couplers(d.model, q);
  Eigen::VectorXd Q;
  d.applied_forces(q, nullptr, activation(), Q);
  // The moving coordinates' forces, through the coupling, on the DOF angles.
  Eigen::VectorXd mobility_force = Eigen::VectorXd::Zero(d.tree->mobilities());
  for (int k : d.moving) mobility_force[d.mobility[static_cast<std::size_t>(k)]] = Q[k];
  return d.coupling(q).transpose() * mobility_force;
}

std::vector<Transform> SeatedDynamics::body_poses() const {
  // Simbody's poses of the moving bodies, by model body (identity for the others: ground-fixed
  // bodies are not in Simbody's tree).
  std::vector<Transform> out(impl_->model.bodies.size());
  const std::vector<simbody::Transform34> poses = impl_->tree->body_poses();
  for (std::size_t b = 0; b < impl_->simbody_body.size(); ++b) {
    const int i = impl_->simbody_body[b];
    if (i < 0) continue;
    out[b].R = poses[static_cast<std::size_t>(i)].leftCols<3>();
    out[b].p = poses[static_cast<std::size_t>(i)].col(3);
  }
  return out;
}

}  // namespace trunkfes
