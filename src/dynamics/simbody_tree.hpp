// The seated chain as Simbody sees it (the dynamics stage's own header). Simbody 3.7's headers do
// not compile as C++20, so Simbody is used from one C++17 file (simbody_tree.cpp) through this
// plain interface; seated_dynamics.cpp, C++20, builds the chain from the model and supplies the
// forces. Transforms are 3x4 (rotation, then position), metres and radians.
#pragma once
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Dense>

namespace trunkfes::simbody {

using Transform34 = Eigen::Matrix<double, 3, 4>;

// A scalar function of one mobilizer coordinate, with its first two derivatives.
class AxisFunction {
 public:
  virtual ~AxisFunction() = default;
  virtual double value(double x) const = 0;
  virtual double derivative(double x, int order) const = 0;  // order 1 or 2
  // Whether value(x) = slope x exactly (a linear function through 0): such rotations become a
  // native Simbody mobilizer, much faster than the generic FunctionBased one.
  virtual bool proportional(double& slope) const {
    slope = 0.0;
    return false;
  }
};

// One of a mobilizer's six spatial axes (three rotations, body-fixed and successive, then three
// translations in the inboard frame), as Simbody's FunctionBased mobilizer takes them.
struct SpatialAxis {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  int coordinate = -1;                           // index among the mobilizer's q's; -1: the constant below
  std::shared_ptr<const AxisFunction> function;  // of that coordinate
  double constant = 0.0;
};

struct BodySpec {
  double mass = 0.0;
  Eigen::Vector3d mass_center = Eigen::Vector3d::Zero();  // in the body frame
  std::array<double, 6> inertia{};                        // Ixx Iyy Izz Ixy Ixz Iyz about the mass centre
  int parent = -1;                                        // an earlier BodySpec, or -1: ground
  Transform34 parent_frame, body_frame;                   // F in the parent, M in the body
  int coordinates = 0;                                    // 0: welded at parent_frame = body_frame
  std::array<SpatialAxis, 6> axes;
};

// A body whose three rotations are proportional functions of its three coordinates in order, about
// orthonormal axes, with constant translations (every lumbar level of the built-in model), is
// given Simbody's native Gimbal mobilizer in frames turned to those axes: the same motion as the
// FunctionBased mobilizer, without its generic per-call cost. The Tree's q, u and forces stay in
// the BodySpec's coordinates either way.

// q(dependent) = scale f(q(independent)), each a (body, coordinate) pair.
struct CouplerSpec {
  int dependent_body = 0, dependent_coordinate = 0, independent_body = 0, independent_coordinate = 0;
  std::shared_ptr<const AxisFunction> function;
  double scale = 1.0;
};

// Generalized forces on every mobility (in mobility order, u-like) at time t, coordinates q and
// speeds u (both in that order); and the potential energy of those forces, for the energy.
using ForceFunction = std::function<void(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& u, Eigen::VectorXd& force)>;
using EnergyFunction = std::function<double(const Eigen::VectorXd& q)>;

class Tree {
 public:
  Tree(const std::vector<BodySpec>& bodies, const std::vector<CouplerSpec>& couplers, ForceFunction force, EnergyFunction energy);
  ~Tree();
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  int mobilities() const;
  int mobility_index(int body, int coordinate) const;  // where a body's coordinate sits in q and u

  // Time 0 at q, u (mobility order); the integrator's relative accuracy.
  void start(const Eigen::VectorXd& q, const Eigen::VectorXd& u, double accuracy);
  // Integrates to time t; `restart` first when the forces changed discontinuously.
  void advance_to(double t, bool restart);
  double time() const;
  Eigen::VectorXd q() const, u() const;
  // Sets the state directly (time, q, u in mobility order), as the reduced-coordinate integration
  // of seated_dynamics.cpp does at every force evaluation; the error-controlled integrator, if
  // started, is dropped.
  void set_state(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& u);
  // At the current state: M V (mobilities x columns of V), and the inverse-dynamics residual
  // M udot + c(q, u) - f for accelerations udot and applied mobility forces f, the constraints
  // ignored (c: the Coriolis and gyroscopic forces).
  Eigen::MatrixXd mass_times(const Eigen::MatrixXd& V) const;
  Eigen::VectorXd residual(const Eigen::VectorXd& udot, const Eigen::VectorXd& f) const;
  double kinetic_energy() const;
  // Every body's pose in ground at the current q (3x4 per BodySpec).
  std::vector<Transform34> body_poses() const;

  struct Impl;  // Simbody's objects (simbody_tree.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace trunkfes::simbody
