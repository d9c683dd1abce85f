// The seated chain on Simbody (simbody_tree.hpp). C++17: Simbody 3.7's headers are not C++20.
#include "simbody_tree.hpp"

#include <Simbody.h>
#include <cmath>
#include <utility>

namespace trunkfes::simbody {
namespace {

SimTK::Vec3 simtk(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

SimTK::Transform simtk(const Transform34& X) {
  SimTK::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = X(i, j);
  return {SimTK::Rotation(R, true), SimTK::Vec3(X(0, 3), X(1, 3), X(2, 3))};  // already orthonormal
}

// A spatial axis's function for Simbody's FunctionBased mobilizer.
class SimbodyAxisFunction final : public SimTK::Function {
 public:
  explicit SimbodyAxisFunction(std::shared_ptr<const AxisFunction> f) : f_(std::move(f)) {}
  SimTK::Real calcValue(const SimTK::Vector& x) const override { return f_->value(x[0]); }
  SimTK::Real calcDerivative(const SimTK::Array_<int>& which, const SimTK::Vector& x) const override {
    return which.size() <= 2 ? f_->derivative(x[0], static_cast<int>(which.size())) : 0.0;
  }
  int getArgumentSize() const override { return 1; }
  int getMaxDerivativeOrder() const override { return 2; }

 private:
  std::shared_ptr<const AxisFunction> f_;
};

// A coupler q_dep = s f(q_ind) as Simbody's constraint g(q_dep, q_ind) = q_dep - s f(q_ind) = 0.
// Simbody's coordinates are s_dep and s_ind times the BodySpec's (a Gimbal's scale; 1 otherwise).
class SimbodyCouplerFunction final : public SimTK::Function {
 public:
  SimbodyCouplerFunction(std::shared_ptr<const AxisFunction> f, double scale, double s_dep, double s_ind)
      : f_(std::move(f)), scale_(scale), s_dep_(s_dep), s_ind_(s_ind) {}
  SimTK::Real calcValue(const SimTK::Vector& x) const override { return x[0] / s_dep_ - scale_ * f_->value(x[1] / s_ind_); }
  SimTK::Real calcDerivative(const SimTK::Array_<int>& which, const SimTK::Vector& x) const override {
    if (which.size() == 1) return which[0] == 0 ? 1.0 / s_dep_ : -scale_ * f_->derivative(x[1] / s_ind_, 1) / s_ind_;
    if (which.size() == 2 && which[0] == 1 && which[1] == 1)
      return -scale_ * f_->derivative(x[1] / s_ind_, 2) / (s_ind_ * s_ind_);
    return 0.0;
  }
  int getArgumentSize() const override { return 2; }
  int getMaxDerivativeOrder() const override { return 2; }

 private:
  std::shared_ptr<const AxisFunction> f_;
  double scale_, s_dep_, s_ind_;
};

Eigen::VectorXd eigen(const SimTK::Vector& v) {
  Eigen::VectorXd out(v.size());
  for (int i = 0; i < v.size(); ++i) out[i] = v[i];
  return out;
}

}  // namespace

struct Tree::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<SimTK::MobilizedBodyIndex> mobod;  // per BodySpec
  ForceFunction force;
  EnergyFunction energy;
  SimTK::State initial, current;  // current: set_state's, when no integrator runs
  std::unique_ptr<SimTK::RungeKuttaMersonIntegrator> integrator;
  const SimTK::State& state() const { return integrator ? integrator->getState() : current; }
  // Per mobility: Simbody's coordinate over the BodySpec's (a Gimbal's s_i k_i; 1 otherwise). The
  // speeds scale alike, so generalized forces scale by its inverse and M by it on both sides.
  Eigen::VectorXd scale;
  mutable Eigen::VectorXd q_scratch, u_scratch, f_scratch;
};

namespace {

// Simbody's force element: the caller's forces on the mobilities.
class CallbackForce final : public SimTK::Force::Custom::Implementation {
 public:
  explicit CallbackForce(const Tree::Impl* impl) : impl_(impl) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    impl_->q_scratch = eigen(s.getQ()).cwiseQuotient(impl_->scale);
    impl_->u_scratch = eigen(s.getU()).cwiseQuotient(impl_->scale);
    impl_->force(s.getTime(), impl_->q_scratch, impl_->u_scratch, impl_->f_scratch);
    for (int i = 0; i < mobility_forces.size(); ++i) mobility_forces[i] += impl_->f_scratch[i] / impl_->scale[i];
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    return impl_->energy(eigen(s.getQ()).cwiseQuotient(impl_->scale));
  }

 private:
  const Tree::Impl* impl_;
};

// The Gimbal form of a FunctionBased body (simbody_tree.hpp), if it has one: each rotation i a
// proportional function k_i q_i about axis a_i, orthonormal, translations constant. With a'_i = s_i
// a_i (s_1 = -1 where the axes are left-handed) forming the rotation B, R(a_i, k_i q_i) =
// B R(e_i, s_i k_i q_i) B', so X_FM = Tr(p) B Gimbal(s k q) B': the Gimbal's frames are F Tr(p) B
// and M B, and its coordinates are s_i k_i times the body's.
struct GimbalForm {
  SimTK::Transform parent_frame, body_frame;
  SimTK::Vec3 scale;
};

bool gimbal_form(const BodySpec& b, GimbalForm& out) {
  if (b.coordinates != 3) return false;
  Eigen::Matrix3d B;
  for (int i = 0; i < 3; ++i) {
    const SpatialAxis& a = b.axes[static_cast<std::size_t>(i)];
    double slope = 0.0;
    if (a.coordinate != i || !a.function || !a.function->proportional(slope) || slope == 0.0) return false;
    if (std::abs(a.axis.norm() - 1.0) > 1e-12) return false;
    B.col(i) = a.axis;
    out.scale[i] = slope;
  }
  if ((B.transpose() * B - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-12) return false;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 3; i < 6; ++i) {
    const SpatialAxis& a = b.axes[static_cast<std::size_t>(i)];
    if (a.coordinate >= 0) return false;
    p += a.constant * a.axis;
  }
  if (B.determinant() < 0) {
    B.col(0) = -B.col(0);
    out.scale[0] = -out.scale[0];
  }
  Transform34 turn = Transform34::Zero();
  turn.leftCols<3>() = B;
  const SimTK::Transform rotate = simtk(turn);
  out.parent_frame = simtk(b.parent_frame) * SimTK::Transform(simtk(p)) * rotate;
  out.body_frame = simtk(b.body_frame) * rotate;
  return true;
}

SimTK::MobilizedBody add_body(SimTK::SimbodyMatterSubsystem& matter, const std::vector<SimTK::MobilizedBodyIndex>& mobod,
                              const BodySpec& b, SimTK::Vec3& scale) {
  const SimTK::Vec3 com = simtk(b.mass_center);
  const auto& I = b.inertia;
  const SimTK::Inertia about_com(I[0], I[1], I[2], I[3], I[4], I[5]);
  const SimTK::Body::Rigid body(SimTK::MassProperties(b.mass, com, about_com.shiftFromMassCenter(com, b.mass)));
  SimTK::MobilizedBody& parent =
      b.parent >= 0 ? matter.updMobilizedBody(mobod[static_cast<std::size_t>(b.parent)]) : matter.updGround();
  if (b.coordinates == 0) return SimTK::MobilizedBody::Weld(parent, simtk(b.parent_frame), body, simtk(b.body_frame));
  scale = SimTK::Vec3(1.0);
  if (GimbalForm g; gimbal_form(b, g)) {
    scale = g.scale;
    return SimTK::MobilizedBody::Gimbal(parent, g.parent_frame, body, g.body_frame);
  }
  SimTK::Array_<const SimTK::Function*> functions;
  SimTK::Array_<SimTK::Array_<int>> arguments;
  SimTK::Array_<SimTK::Vec3> axes;
  for (const SpatialAxis& a : b.axes) {
    axes.push_back(simtk(a.axis));
    if (a.coordinate >= 0) {
      functions.push_back(new SimbodyAxisFunction(a.function));  // the mobilizer owns its functions
      arguments.push_back(SimTK::Array_<int>(1, a.coordinate));
    } else {
      functions.push_back(new SimTK::Function::Constant(a.constant, 0));
      arguments.push_back(SimTK::Array_<int>());
    }
  }
  return SimTK::MobilizedBody::FunctionBased(parent, simtk(b.parent_frame), body, simtk(b.body_frame), b.coordinates, functions,
                                             arguments, axes);
}

}  // namespace

Tree::Tree(const std::vector<BodySpec>& bodies, const std::vector<CouplerSpec>& couplers, ForceFunction force,
           EnergyFunction energy)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.force = std::move(force);
  d.energy = std::move(energy);
  std::vector<SimTK::Vec3> scales;
  for (const BodySpec& b : bodies) {
    SimTK::Vec3 scale(1.0);
    d.mobod.push_back(add_body(d.matter, d.mobod, b, scale).getMobilizedBodyIndex());
    scales.push_back(scale);
  }
  for (const CouplerSpec& c : couplers) {
    SimTK::Array_<SimTK::MobilizedBodyIndex> which;
    which.push_back(d.mobod[static_cast<std::size_t>(c.dependent_body)]);
    which.push_back(d.mobod[static_cast<std::size_t>(c.independent_body)]);
    SimTK::Array_<SimTK::MobilizerQIndex> index;
    index.push_back(SimTK::MobilizerQIndex(c.dependent_coordinate));
    index.push_back(SimTK::MobilizerQIndex(c.independent_coordinate));
    // The handle may go: the matter subsystem owns the constraint.
    const double s_dep = scales[static_cast<std::size_t>(c.dependent_body)][c.dependent_coordinate];
    const double s_ind = scales[static_cast<std::size_t>(c.independent_body)][c.independent_coordinate];
    const SimTK::Constraint::CoordinateCoupler coupler(d.matter, new SimbodyCouplerFunction(c.function, c.scale, s_dep, s_ind),
                                                       which, index);
  }
  const SimTK::Force::Custom engine_forces(d.forces, new CallbackForce(impl_.get()));  // owned by the force subsystem
  d.system.realizeTopology();
  d.initial = d.system.getDefaultState();
  d.system.realizeModel(d.initial);
  d.current = d.initial;
  d.scale = Eigen::VectorXd::Ones(d.initial.getNU());
  for (std::size_t i = 0; i < bodies.size(); ++i)
    for (int c = 0; c < bodies[i].coordinates; ++c)
      d.scale[d.matter.getMobilizedBody(d.mobod[i]).getFirstUIndex(d.initial) + c] = scales[i][c];
}

Tree::~Tree() = default;

int Tree::mobilities() const { return impl_->initial.getNU(); }

int Tree::mobility_index(int body, int coordinate) const {
  const SimTK::MobilizedBody& m = impl_->matter.getMobilizedBody(impl_->mobod[static_cast<std::size_t>(body)]);
  return m.getFirstUIndex(impl_->initial) + coordinate;  // FunctionBased: q' = u, one q per u
}

void Tree::start(const Eigen::VectorXd& q, const Eigen::VectorXd& u, double accuracy) {
  Impl& d = *impl_;
  SimTK::State s = d.initial;
  for (int i = 0; i < s.getNQ(); ++i) s.updQ()[i] = q[i] * d.scale[i];
  for (int i = 0; i < s.getNU(); ++i) s.updU()[i] = u[i] * d.scale[i];
  s.setTime(0.0);
  d.integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(d.system);
  d.integrator->setAccuracy(accuracy);
  d.integrator->setConstraintTolerance(1e-10);
  d.integrator->initialize(s);
}

void Tree::advance_to(double t, bool restart) {
  // The forces changed at the current time: the integrator starts afresh from the state reached.
  if (restart) impl_->integrator->reinitialize(SimTK::Stage::Dynamics, false);
  // stepTo returns at every interruption (the start of a continuous interval, say): until t. t is
  // also a scheduled event, so no internal step passes it: the state reached is t's own, not an
  // interpolation before an advanced state that the next restart would start from.
  while (impl_->integrator->getTime() < t) impl_->integrator->stepTo(t, t);
}

double Tree::time() const { return impl_->state().getTime(); }

Eigen::VectorXd Tree::q() const { return eigen(impl_->state().getQ()).cwiseQuotient(impl_->scale); }
Eigen::VectorXd Tree::u() const { return eigen(impl_->state().getU()).cwiseQuotient(impl_->scale); }

void Tree::set_state(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
  Impl& d = *impl_;
  d.integrator.reset();
  SimTK::State& s = d.current;
  s.setTime(t);
  for (int i = 0; i < s.getNQ(); ++i) s.updQ()[i] = q[i] * d.scale[i];
  for (int i = 0; i < s.getNU(); ++i) s.updU()[i] = u[i] * d.scale[i];
  d.system.realize(s, SimTK::Stage::Velocity);
}

Eigen::MatrixXd Tree::mass_times(const Eigen::MatrixXd& V) const {
  const SimTK::State& s = impl_->state();
  impl_->system.realize(s, SimTK::Stage::Position);
  const int n = s.getNU();
  SimTK::Vector v(n), Mv(n);
  Eigen::MatrixXd out(n, V.cols());
  for (Eigen::Index c = 0; c < V.cols(); ++c) {
    for (int i = 0; i < n; ++i) v[i] = V(i, c) * impl_->scale[i];
    impl_->matter.multiplyByM(s, v, Mv);
    for (int i = 0; i < n; ++i) out(i, c) = Mv[i] * impl_->scale[i];
  }
  return out;
}

Eigen::VectorXd Tree::residual(const Eigen::VectorXd& udot, const Eigen::VectorXd& f) const {
  const SimTK::State& s = impl_->state();
  impl_->system.realize(s, SimTK::Stage::Velocity);
  const int n = s.getNU();
  SimTK::Vector known_udot(n), applied(n), out(n);
  for (int i = 0; i < n; ++i) {
    known_udot[i] = udot[i] * impl_->scale[i];
    applied[i] = f[i] / impl_->scale[i];
  }
  const SimTK::Vector_<SimTK::SpatialVec> no_body_forces(impl_->matter.getNumBodies(),
                                                         SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  impl_->matter.calcResidualForceIgnoringConstraints(s, applied, no_body_forces, known_udot, out);
  return eigen(out).cwiseProduct(impl_->scale);
}

double Tree::kinetic_energy() const {
  const SimTK::State& s = impl_->state();
  impl_->system.realize(s, SimTK::Stage::Velocity);
  return impl_->matter.calcKineticEnergy(s);
}

std::vector<Transform34> Tree::body_poses() const {
  const SimTK::State& s = impl_->state();
  impl_->system.realize(s, SimTK::Stage::Position);
  std::vector<Transform34> out;
  for (const SimTK::MobilizedBodyIndex i : impl_->mobod) {
    const SimTK::Transform& X = impl_->matter.getMobilizedBody(i).getBodyTransform(s);
    Transform34 T;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T(r, c) = X.R().asMat33()(r, c);
      T(r, 3) = X.p()[r];
    }
    out.push_back(T);
  }
  return out;
}

}  // namespace trunkfes::simbody
