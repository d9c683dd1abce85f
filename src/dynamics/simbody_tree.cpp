// The seated chain on Simbody (simbody_tree.hpp). C++17: Simbody 3.7's headers are not C++20.
#include "simbody_tree.hpp"

#include <Simbody.h>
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
class SimbodyCouplerFunction final : public SimTK::Function {
 public:
  SimbodyCouplerFunction(std::shared_ptr<const AxisFunction> f, double scale) : f_(std::move(f)), scale_(scale) {}
  SimTK::Real calcValue(const SimTK::Vector& x) const override { return x[0] - scale_ * f_->value(x[1]); }
  SimTK::Real calcDerivative(const SimTK::Array_<int>& which, const SimTK::Vector& x) const override {
    if (which.size() == 1) return which[0] == 0 ? 1.0 : -scale_ * f_->derivative(x[1], 1);
    if (which.size() == 2 && which[0] == 1 && which[1] == 1) return -scale_ * f_->derivative(x[1], 2);
    return 0.0;
  }
  int getArgumentSize() const override { return 2; }
  int getMaxDerivativeOrder() const override { return 2; }

 private:
  std::shared_ptr<const AxisFunction> f_;
  double scale_;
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
  SimTK::State initial;
  std::unique_ptr<SimTK::RungeKuttaMersonIntegrator> integrator;
  mutable Eigen::VectorXd q_scratch, u_scratch, f_scratch;
};

namespace {

// Simbody's force element: the caller's forces on the mobilities.
class CallbackForce final : public SimTK::Force::Custom::Implementation {
 public:
  explicit CallbackForce(const Tree::Impl* impl) : impl_(impl) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    impl_->q_scratch = eigen(s.getQ());
    impl_->u_scratch = eigen(s.getU());
    impl_->force(s.getTime(), impl_->q_scratch, impl_->u_scratch, impl_->f_scratch);
    for (int i = 0; i < mobility_forces.size(); ++i) mobility_forces[i] += impl_->f_scratch[i];
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override { return impl_->energy(eigen(s.getQ())); }

 private:
  const Tree::Impl* impl_;
};

SimTK::MobilizedBody add_body(SimTK::SimbodyMatterSubsystem& matter, const std::vector<SimTK::MobilizedBodyIndex>& mobod,
                              const BodySpec& b) {
  const SimTK::Vec3 com = simtk(b.mass_center);
  const auto& I = b.inertia;
  const SimTK::Inertia about_com(I[0], I[1], I[2], I[3], I[4], I[5]);
  const SimTK::Body::Rigid body(SimTK::MassProperties(b.mass, com, about_com.shiftFromMassCenter(com, b.mass)));
  SimTK::MobilizedBody& parent =
      b.parent >= 0 ? matter.updMobilizedBody(mobod[static_cast<std::size_t>(b.parent)]) : matter.updGround();
  if (b.coordinates == 0) return SimTK::MobilizedBody::Weld(parent, simtk(b.parent_frame), body, simtk(b.body_frame));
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
  for (const BodySpec& b : bodies) d.mobod.push_back(add_body(d.matter, d.mobod, b).getMobilizedBodyIndex());
  for (const CouplerSpec& c : couplers) {
    SimTK::Array_<SimTK::MobilizedBodyIndex> which;
    which.push_back(d.mobod[static_cast<std::size_t>(c.dependent_body)]);
    which.push_back(d.mobod[static_cast<std::size_t>(c.independent_body)]);
    SimTK::Array_<SimTK::MobilizerQIndex> index;
    index.push_back(SimTK::MobilizerQIndex(c.dependent_coordinate));
    index.push_back(SimTK::MobilizerQIndex(c.independent_coordinate));
    // The handle may go: the matter subsystem owns the constraint.
    const SimTK::Constraint::CoordinateCoupler coupler(d.matter, new SimbodyCouplerFunction(c.function, c.scale), which, index);
  }
  const SimTK::Force::Custom engine_forces(d.forces, new CallbackForce(impl_.get()));  // owned by the force subsystem
  d.system.realizeTopology();
  d.initial = d.system.getDefaultState();
  d.system.realizeModel(d.initial);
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
  for (int i = 0; i < s.getNQ(); ++i) s.updQ()[i] = q[i];
  for (int i = 0; i < s.getNU(); ++i) s.updU()[i] = u[i];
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

double Tree::time() const { return impl_->integrator ? impl_->integrator->getTime() : 0.0; }

Eigen::VectorXd Tree::q() const { return eigen((impl_->integrator ? impl_->integrator->getState() : impl_->initial).getQ()); }
Eigen::VectorXd Tree::u() const { return eigen((impl_->integrator ? impl_->integrator->getState() : impl_->initial).getU()); }

double Tree::kinetic_energy() const {
  const SimTK::State& s = impl_->integrator->getState();
  impl_->system.realize(s, SimTK::Stage::Velocity);
  return impl_->matter.calcKineticEnergy(s);
}

Eigen::MatrixXd Tree::mass_matrix() const {
  const SimTK::State& s = impl_->integrator->getState();
  impl_->system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  impl_->matter.calcM(s, M);
  Eigen::MatrixXd out(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i)
    for (int j = 0; j < M.ncol(); ++j) out(i, j) = M(i, j);
  return out;
}

std::vector<Transform34> Tree::body_poses() const {
  const SimTK::State& s = impl_->integrator ? impl_->integrator->getState() : impl_->initial;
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
