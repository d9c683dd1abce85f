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
  bool linear() const { return linear_; }
  bool proportional(double& slope) const override {
    slope = f_->derivative(0.0);
    return linear_ && f_->value(0.0) == 0.0;
  }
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
  std::vector<bool> is_moving;      // per model coordinate: the DOFs' and those coupled to them, which Simbody carries
  std::vector<int> moving;          // those coordinates, in order
  std::vector<bool> is_dof;         // per model coordinate: one of dof_coordinate
  std::vector<int> mobility;        // per model coordinate: its index in Simbody's q and u, or -1 (held)
  std::vector<int> simbody_body;    // per model body: its Simbody body (BodySpec index), or -1 (fixed to the seat)
  std::vector<double> base_q;       // the nominal seated coordinates (the held ones stay there)
  std::vector<int> case_muscles;    // the case's muscles and their channels
  std::vector<int> muscle_channel;
  std::vector<int> geometry_muscles;  // the case's muscles, each once, sorted: the only paths evaluated
  Vec3 gravity = Vec3::Zero();        // the seat's, ground frame (m/s^2)
  std::unique_ptr<simbody::Tree> tree;
  Eigen::MatrixXd C;  // FixedStep: d(mobility q)/d(DOF angle), constant (linear couplers)
  bool started = false;

  // Inputs of the current step: excitations and the activations they start from (at step_start).
  Eigen::VectorXd excitation, activation_start;
  double step_start = 0.0;
  Vec3 seat_acceleration = Vec3::Zero(), shoulder_force = Vec3::Zero();

  // Scratch of the force evaluation (one object per thread).
  mutable PoseWorkspace pose;
  mutable Eigen::VectorXd Q, mobility_q, mobility_u, mobility_force, activation_now;
  mutable Eigen::MatrixXd per_channel;  // nq x channels
  mutable std::vector<double> q_now;

  Impl(const Model& m, const SeatedSetup& s, const Case& cs, const DynamicsSettings& ds)
      : model(m), setup(s), c(cs), settings(ds), pose(make_pose_workspace(m)) {}

  void resolve_dofs();
  void build_tree();
  simbody::BodySpec body_spec(const Joint& j, const std::vector<int>& body_index, const KinematicsWorkspace& base,
                              std::vector<int>& own) const;
  void coordinates_of(const Eigen::VectorXd& mobility_q, std::vector<double>& q) const;
  void coordinates_at(const Eigen::VectorXd& dof_angle, std::vector<double>& q) const;
  Eigen::VectorXd dof_angles_of(const std::vector<double>& q) const;
  Eigen::VectorXd dof_velocities() const;  // now, from Simbody's speeds
  // Per model coordinate (q or generalized forces) -> Simbody's mobility order, the held ones dropped.
  template <class Values>
  void to_mobilities(const Values& values, Eigen::VectorXd& out) const {
    out.setZero(tree->mobilities());
    for (int k : moving) out[mobility[static_cast<std::size_t>(k)]] = values[static_cast<std::size_t>(k)];
  }
  void activation_at(double t, Eigen::VectorXd& a) const;
  Eigen::VectorXd activation_at(double t) const {
    Eigen::VectorXd a;
    activation_at(t, a);
    return a;
  }
  void applied_forces(const std::vector<double>& q, const Eigen::VectorXd* u, const Eigen::VectorXd& activation,
                      Eigen::VectorXd& out) const;
  void channel_joint_forces(Eigen::MatrixXd& out) const;
  void keep_dof_rows(Eigen::Ref<Eigen::MatrixXd> joint_level) const;
  double potential(const std::vector<double>& q) const;
  Eigen::MatrixXd coupling(const std::vector<double>& q) const;
  Eigen::VectorXd dof_acceleration(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) const;
  void set_fixed_step_state(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) const;
  void advance_fixed_step(double seconds);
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
  is_moving.assign(model.coordinates.size(), false);
  for (int k : dof_coordinate) is_moving[static_cast<std::size_t>(k)] = true;
  is_dof = is_moving;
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
    if (is_moving[static_cast<std::size_t>(k)]) own.push_back(k);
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
    for (int k : model.body_coordinates[static_cast<std::size_t>(j.child_body)]) moves |= is_moving[static_cast<std::size_t>(k)];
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
    auto f = std::make_shared<ModelFunction>(cp.function);
    // The fixed-step integration's state is the DOF angles: every coupled coordinate follows them
    // with a constant Jacobian, so no velocity-product term is left out.
    if (settings.integrator == Integrator::FixedStep && !f->linear())
      throw InputError(model.source_file + ": coupler of '" + model.coordinates[static_cast<std::size_t>(cp.dependent)].name +
                       "' is a " + cp.function->type_name() +
                       ": the fixed-step simulation needs linear couplers (use the error-controlled integrator)");
    if (settings.integrator == Integrator::ErrorControlled) couplers.push_back({db, dq, ib, iq, std::move(f), cp.scale_factor});
  }
  tree = std::make_unique<simbody::Tree>(
      bodies, couplers,
      [this](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& u, Eigen::VectorXd& force) {
        coordinates_of(q, q_now);
        activation_at(t, activation_now);
        applied_forces(q_now, &u, activation_now, Q);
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
  if (settings.integrator == Integrator::FixedStep) C = coupling(base_q);
}

void SeatedDynamics::Impl::coordinates_of(const Eigen::VectorXd& mobility_q, std::vector<double>& q) const {
  q = base_q;
  for (int k : moving) q[static_cast<std::size_t>(k)] = mobility_q[mobility[static_cast<std::size_t>(k)]];
}

// Every model coordinate at these DOF angles: the held ones at base, the coupled ones from their couplers.
void SeatedDynamics::Impl::coordinates_at(const Eigen::VectorXd& dof_angle, std::vector<double>& q) const {
  q = base_q;
  for (std::size_t j = 0; j < dof_coordinate.size(); ++j)
    q[static_cast<std::size_t>(dof_coordinate[j])] = dof_angle[static_cast<Eigen::Index>(j)] / dof_weight[j];
  apply_couplers(model, q);
}

Eigen::VectorXd SeatedDynamics::Impl::dof_angles_of(const std::vector<double>& q) const {
  Eigen::VectorXd a(static_cast<Eigen::Index>(dof_coordinate.size()));
  for (std::size_t j = 0; j < dof_coordinate.size(); ++j)
    a[static_cast<Eigen::Index>(j)] = dof_weight[j] * q[static_cast<std::size_t>(dof_coordinate[j])];
  return a;
}

Eigen::VectorXd SeatedDynamics::Impl::dof_velocities() const {
  const Eigen::VectorXd u = tree->u();
  Eigen::VectorXd v(static_cast<Eigen::Index>(dof_coordinate.size()));
  for (std::size_t j = 0; j < dof_coordinate.size(); ++j)
    v[static_cast<Eigen::Index>(j)] = dof_weight[j] * u[mobility[static_cast<std::size_t>(dof_coordinate[j])]];
  return v;
}

void SeatedDynamics::Impl::activation_at(double t, Eigen::VectorXd& a) const {
  // da/dt = (u - a) / tau with u constant through the step: exact.
  a.resize(activation_start.size());
  const double dt = std::max(0.0, t - step_start);
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double u = excitation[k];
    const double tau = u > activation_start[k] ? settings.activation_time : settings.deactivation_time;
    a[k] = u + (activation_start[k] - u) * std::exp(-dt / tau);
  }
}

// Generalized forces on every model coordinate (joint level) at q: gravity (the seat's, less
// the seat's acceleration), the case's muscles at `activation`, the DOFs' passive moments and
// damping (with speeds `u`, mobility order; none when null). With tissue-carried levels, only
// the DOF coordinates keep theirs.
void SeatedDynamics::Impl::applied_forces(const std::vector<double>& q, const Eigen::VectorXd* u,
                                          const Eigen::VectorXd& activation, Eigen::VectorXd& out) const {
  pose.kin.q = q;
  compute_kinematics(model, pose.kin, KinematicsLevel::PosesAndJacobians);
  // d'Alembert: the seat's acceleration as a uniform field.
  gravity_generalized_force(model, pose.kin, gravity - seat_acceleration, out);
  if (settings.muscles) {
    channel_joint_forces(per_channel);
    out.noalias() += per_channel * activation;
  }
  if (!shoulder_force.isZero(0.0))
    for (const SeatedSetup::LoadPoint& h : setup.hand_points)
      add_point_force_generalized_force(model, pose.kin, h.body, pose.kin.body_in_ground[h.body].p,
                                        shoulder_force / static_cast<double>(setup.hand_points.size()), 1.0, out);
  for (std::size_t j = 0; j < setup.dofs.size(); ++j) {
    const int k = dof_coordinate[j];
    const double w = dof_weight[j];
    // A moment M about the DOF angle w q is the generalized force w M on q.
    double moment = dof_passive_moment(setup, setup.dofs[j], q);
    if (u) moment -= settings.dof_damping * w * (*u)[mobility[static_cast<std::size_t>(k)]];
    out[k] += w * moment;
  }
  keep_dof_rows(out);
}

// Per unit activation of each channel, its muscles' joint-level generalized forces (nq x
// channels), at the kinematics in `pose` (Jacobians computed): F = Fmax_stim fL cos(alpha) on the
// joint-level moment arms.
void SeatedDynamics::Impl::channel_joint_forces(Eigen::MatrixXd& out) const {
  compute_muscle_geometry(model, pose.kin, geometry_muscles, pose.geometry);
  out.setZero(static_cast<Eigen::Index>(model.coordinates.size()), static_cast<Eigen::Index>(c.channels.size()));
  for (std::size_t n = 0; n < case_muscles.size(); ++n) {
    const int i = case_muscles[n];
    const MusculotendonState st = musculotendon_state(model.muscles[static_cast<std::size_t>(i)], pose.geometry.length[i]);
    out.col(muscle_channel[n]) +=
        pose.geometry.moment_arm.row(i).transpose() * (setup.subject.stimulated_force_factor * st.max_active_force);
  }
}

// With tissue-carried levels, the coupled levels' static loads are the tissue's: only the DOF
// coordinates' joint-level rows remain.
void SeatedDynamics::Impl::keep_dof_rows(Eigen::Ref<Eigen::MatrixXd> joint_level) const {
  if (settings.coupled_levels != CoupledLevels::Tissue) return;
  for (std::size_t k = 0; k < model.coordinates.size(); ++k)
    if (!is_dof[k]) joint_level.row(static_cast<Eigen::Index>(k)).setZero();
}

double SeatedDynamics::Impl::potential(const std::vector<double>& q) const {
  KinematicsWorkspace& kin = pose.kin;
  kin.q = q;
  compute_kinematics(model, kin, KinematicsLevel::Poses);
  double v = 0.0;
  const Vec3 g = gravity - seat_acceleration;
  for (std::size_t b = 1; b < model.bodies.size(); ++b)
    v -= model.bodies[b].mass * g.dot(kin.body_in_ground[b].apply(model.bodies[b].mass_center));
  for (const EquilibriumDof& d : setup.dofs) v += dof_passive_energy(setup, d, q);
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

// The DOFs' accelerations (rad/s^2) in the fixed-step integration, at time t, DOF angles x and
// velocities v: with the moving coordinates q = q(x) and speeds C v (C constant), Lagrange's
// equations on the DOF angles are C'MC x'' = C'(f - c), where the inverse-dynamics residual at zero
// acceleration is c - f.
Eigen::VectorXd SeatedDynamics::Impl::dof_acceleration(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) const {
  set_fixed_step_state(t, x, v);
  activation_at(t, activation_now);
  applied_forces(q_now, &mobility_u, activation_now, Q);
  to_mobilities(Q, mobility_force);
  const Eigen::VectorXd bias = tree->residual(Eigen::VectorXd::Zero(mobility_u.size()), mobility_force);
  const Eigen::MatrixXd M = C.transpose() * tree->mass_times(C);
  return M.llt().solve(-(C.transpose() * bias));
}

void SeatedDynamics::Impl::set_fixed_step_state(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) const {
  coordinates_at(x, q_now);
  to_mobilities(q_now, mobility_q);
  mobility_u = C * v;
  tree->set_state(t, mobility_q, mobility_u);
}

// Classical Runge-Kutta in the fewest equal steps no longer than settings.step.
void SeatedDynamics::Impl::advance_fixed_step(double seconds) {
  coordinates_of(tree->q(), q_now);
  Eigen::VectorXd x = dof_angles_of(q_now), v = dof_velocities();
  double t = tree->time();
  const double end = t + seconds;
  const auto steps = static_cast<int>(std::max(1.0, std::ceil(seconds / settings.step - 1e-9)));
  const double h = seconds / steps;
  for (int n = 0; n < steps; ++n) {
    const Eigen::VectorXd a1 = dof_acceleration(t, x, v);
    const Eigen::VectorXd x2 = x + 0.5 * h * v, v2 = v + 0.5 * h * a1;
    const Eigen::VectorXd a2 = dof_acceleration(t + 0.5 * h, x2, v2);
    const Eigen::VectorXd x3 = x + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
    const Eigen::VectorXd a3 = dof_acceleration(t + 0.5 * h, x3, v3);
    const Eigen::VectorXd x4 = x + h * v3, v4 = v + h * a3;
    const Eigen::VectorXd a4 = dof_acceleration(t + h, x4, v4);
    x += h / 6 * (v + 2 * v2 + 2 * v3 + v4);
    v += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    t = n + 1 == steps ? end : t + h;
  }
  set_fixed_step_state(t, x, v);
}

SeatedDynamics::SeatedDynamics(const Model& model, const SeatedSetup& setup, const Case& c, const DynamicsSettings& settings)
    : impl_(std::make_unique<Impl>(model, setup, c, settings)) {
  Impl& d = *impl_;
  if (!(settings.step > 0.0) || !(settings.accuracy > 0.0))
    throw InputError("SeatedDynamics: the integrator's step and accuracy must be positive");
  d.resolve_dofs();
  for (std::size_t ch = 0; ch < c.channels.size(); ++ch)
    for (int m : c.channels[ch].muscles) {
      d.case_muscles.push_back(m);
      d.muscle_channel.push_back(static_cast<int>(ch));
    }
  d.geometry_muscles = d.case_muscles;
  std::sort(d.geometry_muscles.begin(), d.geometry_muscles.end());
  d.geometry_muscles.erase(std::unique(d.geometry_muscles.begin(), d.geometry_muscles.end()), d.geometry_muscles.end());
  d.gravity = nominal_seat_gravity(model, setup);
  d.excitation = d.activation_start = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.channels.size()));
  d.build_tree();
}

SeatedDynamics::~SeatedDynamics() = default;

void SeatedDynamics::start_at_posture(double trunk_pitch, double trunk_roll, const Eigen::VectorXd& activation) {
  std::vector<double> q;
  apply_posture(impl_->model, impl_->setup.configuration, trunk_pitch, trunk_roll, q);
  const Eigen::VectorXd angle = impl_->dof_angles_of(q);
  start_at(angle, Eigen::VectorXd::Zero(angle.size()), activation);
}

void SeatedDynamics::start_at(const Eigen::VectorXd& dof_angle, const Eigen::VectorXd& dof_velocity,
                              const Eigen::VectorXd& activation) {
  Impl& d = *impl_;
  d.step_start = 0.0;
  d.activation_start = activation.size() ? activation : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.c.channels.size()));
  d.excitation = d.activation_start;
  if (d.settings.integrator == Integrator::FixedStep) {
    d.set_fixed_step_state(0.0, dof_angle, dof_velocity);
  } else {
    std::vector<double> q;
    d.coordinates_at(dof_angle, q);
    Eigen::VectorXd mq;
    d.to_mobilities(q, mq);
    d.tree->start(mq, d.coupling(q) * dof_velocity, d.settings.accuracy);
  }
  d.started = true;
}

void SeatedDynamics::advance(double seconds, const DynamicsInput& input) {
  Impl& d = *impl_;
  if (!d.started) throw InputError("SeatedDynamics: start it at a posture first");
  if (!(seconds > 0.0) || !std::isfinite(seconds)) throw InputError("SeatedDynamics: advance by a positive, finite time");
  const double t0 = d.tree->time();
  d.activation_start = d.activation_at(t0);
  d.step_start = t0;
  d.excitation = input.excitation.size() ? Eigen::VectorXd(input.excitation.cwiseMax(0.0).cwiseMin(1.0))
                                         : Eigen::VectorXd::Zero(d.activation_start.size());
  d.seat_acceleration = input.seat_acceleration;
  if (!input.shoulder_force.isZero(0.0) && d.setup.hand_points.empty())
    throw InputError(d.model.source_file +
                     ": a push at the shoulders needs the study's hand load points (their bodies' origins)");
  d.shoulder_force = input.shoulder_force;
  if (d.settings.integrator == Integrator::FixedStep)
    d.advance_fixed_step(seconds);
  else
    d.tree->advance_to(t0 + seconds, true);
}

double SeatedDynamics::time() const { return impl_->tree->time(); }

const std::vector<double>& SeatedDynamics::coordinates() const {
  impl_->coordinates_of(impl_->tree->q(), impl_->q_now);
  return impl_->q_now;
}

Eigen::VectorXd SeatedDynamics::dof_angle() const { return impl_->dof_angles_of(coordinates()); }

Eigen::VectorXd SeatedDynamics::dof_velocity() const { return impl_->dof_velocities(); }

Eigen::VectorXd SeatedDynamics::activation() const { return impl_->activation_at(time()); }

double SeatedDynamics::kinetic_energy() const { return impl_->tree->kinetic_energy(); }

double SeatedDynamics::potential_energy() const { return impl_->potential(coordinates()); }

Eigen::MatrixXd SeatedDynamics::dof_mass_matrix() const {
  const Impl& d = *impl_;
  // M C by as many of Simbody's O(n) products as there are DOFs, not the full M.
  const Eigen::MatrixXd C = d.settings.integrator == Integrator::FixedStep ? d.C : d.coupling(coordinates());
  return C.transpose() * d.tree->mass_times(C);
}

Eigen::VectorXd SeatedDynamics::dof_force_at(const Eigen::VectorXd& dof_angle) const {
  const Impl& d = *impl_;
  std::vector<double> q;
  d.coordinates_at(dof_angle, q);
  Eigen::VectorXd Q, mobility_force;
  d.applied_forces(q, nullptr, activation(), Q);
  // The moving coordinates' forces, through the coupling, on the DOF angles.
  d.to_mobilities(Q, mobility_force);
  return d.coupling(q).transpose() * mobility_force;
}

Eigen::MatrixXd SeatedDynamics::channel_dof_forces(const Eigen::VectorXd& dof_angle) const {
  const Impl& d = *impl_;
  std::vector<double> q;
  d.coordinates_at(dof_angle, q);
  d.pose.kin.q = q;
  compute_kinematics(d.model, d.pose.kin, KinematicsLevel::PosesAndJacobians);
  Eigen::MatrixXd joint_level;
  d.channel_joint_forces(joint_level);
  d.keep_dof_rows(joint_level);
  Eigen::MatrixXd mobility_level = Eigen::MatrixXd::Zero(d.tree->mobilities(), joint_level.cols());
  for (int k : d.moving) mobility_level.row(d.mobility[static_cast<std::size_t>(k)]) = joint_level.row(k);
  return d.coupling(q).transpose() * mobility_level;
}

Eigen::VectorXd SeatedDynamics::muscle_force() const {
  const Impl& d = *impl_;
  const std::vector<double>& q = coordinates();
  d.pose.kin.q = q;
  compute_kinematics(d.model, d.pose.kin, KinematicsLevel::Poses);
  compute_muscle_geometry(d.model, d.pose.kin, d.geometry_muscles, d.pose.geometry, GeometryLevel::Lengths);
  const Eigen::VectorXd a = activation();
  Eigen::VectorXd out(static_cast<Eigen::Index>(d.case_muscles.size()));
  for (std::size_t n = 0; n < d.case_muscles.size(); ++n) {
    const int i = d.case_muscles[n];
    const MusculotendonState st = musculotendon_state(d.model.muscles[static_cast<std::size_t>(i)], d.pose.geometry.length[i]);
    out[static_cast<Eigen::Index>(n)] = a[d.muscle_channel[n]] * d.setup.subject.stimulated_force_factor * st.max_active_force;
  }
  return out;
}

void SeatedDynamics::coordinates_at(const Eigen::VectorXd& dof_angle, std::vector<double>& q) const {
  impl_->coordinates_at(dof_angle, q);
}

Eigen::VectorXd SeatedDynamics::dof_angles_of(const std::vector<double>& q) const { return impl_->dof_angles_of(q); }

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
