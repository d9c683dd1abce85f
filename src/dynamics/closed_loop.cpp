// The seated user under the posture controller (closed_loop.hpp).
#include <trunkfes/dynamics/closed_loop.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/units.hpp>

namespace trunkfes {

namespace {

// The linear maps between the DOF angles x and the study's posture: trunk pitch and roll are
// linear in the coordinates, and the coordinates in x (linear couplers), so differences are exact.
struct PostureMaps {
  Eigen::MatrixXd measure;       // 2 x dofs: d(pitch, roll)/dx
  Eigen::MatrixXd direction;     // dofs x 2: dx/d(pitch, roll) along the study's posture mapping
  double pitch0 = 0, roll0 = 0;  // pitch and roll at x = 0
};

PostureMaps posture_maps(const Model& model, const SeatedSetup& setup, const SeatedDynamics& dyn) {
  const auto dofs = static_cast<Eigen::Index>(setup.dofs.size());
  PostureMaps m;
  m.measure.resize(2, dofs);
  m.direction.resize(dofs, 2);
  std::vector<double> q;
  const auto posture_at = [&](const Eigen::VectorXd& x) {
    dyn.coordinates_at(x, q);
    return posture_of(setup.configuration, q);
  };
  const TrunkPosture origin = posture_at(Eigen::VectorXd::Zero(dofs));
  m.pitch0 = origin.pitch;
  m.roll0 = origin.roll;
  for (Eigen::Index j = 0; j < dofs; ++j) {
    const TrunkPosture p = posture_at(Eigen::VectorXd::Unit(dofs, j));
    m.measure(0, j) = p.pitch - origin.pitch;
    m.measure(1, j) = p.roll - origin.roll;
  }
  const auto angles_at = [&](double pitch, double roll) {
    apply_posture(model, setup.configuration, pitch, roll, q);
    return dyn.dof_angles_of(q);
  };
  const Eigen::VectorXd zero = angles_at(0.0, 0.0);
  m.direction.col(0) = angles_at(1.0, 0.0) - zero;
  m.direction.col(1) = angles_at(0.0, 1.0) - zero;
  return m;
}

// The channels' excitations that add the corrective generalized forces on the DOFs to the table's
// `feedforward`, within the stimulator's range [0, 1]: the redistributed pseudo-inverse of control
// allocation (Virnig & Bodden 1994). The minimum-norm least-squares change du = T'(TT' + mu I)^-1 f
// (T the channels' DOF forces per unit excitation) is taken; the channels it drives past a bound
// are held there, what they could not make is asked of the others, until none passes a bound.
// Clipping the first change alone loses most of the correction whenever an antagonist is already
// off (its share of "less" cannot be had).
Eigen::VectorXd allocate_feedback(const Eigen::MatrixXd& T, const Eigen::VectorXd& feedforward, const Eigen::VectorXd& force) {
  Eigen::VectorXd u = feedforward.cwiseMax(0.0).cwiseMin(1.0);
  std::vector<bool> held(static_cast<std::size_t>(u.size()), false);
  Eigen::VectorXd wanted = force;
  for (Eigen::Index round = 0; round < u.size(); ++round) {
    Eigen::MatrixXd Tf = T;  // the free channels' columns
    for (Eigen::Index k = 0; k < u.size(); ++k)
      if (held[static_cast<std::size_t>(k)]) Tf.col(k).setZero();
    const Eigen::MatrixXd TTt = Tf * Tf.transpose();
    const double mu = 1e-9 * std::max(TTt.trace(), 1e-300);
    const Eigen::VectorXd du =
        Tf.transpose() * (TTt + mu * Eigen::MatrixXd::Identity(TTt.rows(), TTt.cols())).ldlt().solve(wanted);
    Eigen::VectorXd next = u + du;
    bool passed = false;
    for (Eigen::Index k = 0; k < u.size(); ++k)
      if (!held[static_cast<std::size_t>(k)] && (next[k] < 0.0 || next[k] > 1.0)) {
        passed = true;
        held[static_cast<std::size_t>(k)] = true;
      }
    if (!passed) return next;
    // Hold the channels that passed a bound at it; ask the rest for what they leave.
    const Eigen::VectorXd before = u;
    for (Eigen::Index k = 0; k < u.size(); ++k)
      if (held[static_cast<std::size_t>(k)]) u[k] = std::clamp(next[k], 0.0, 1.0);
    wanted -= T * (u - before);
  }
  return u;
}

}  // namespace

namespace {

// Per DOF, the loop's stiffness w^2 (1/s^2) and damping 2 zeta w (1/s): the pitch loop's where
// trunk pitch moves the DOF, the roll loop's where roll does, none elsewhere (twist).
struct LoopGains {
  Eigen::VectorXd stiffness, damping;
};

LoopGains loop_gains(const PostureMaps& maps, const FeedbackGains& g) {
  LoopGains out{Eigen::VectorXd::Zero(maps.direction.rows()), Eigen::VectorXd::Zero(maps.direction.rows())};
  for (Eigen::Index j = 0; j < out.stiffness.size(); ++j) {
    const bool by_pitch = maps.direction(j, 0) != 0.0, by_roll = maps.direction(j, 1) != 0.0;
    const double wn = 2 * std::numbers::pi * (by_pitch ? g.pitch_frequency_hz : by_roll ? g.roll_frequency_hz : 0.0);
    const double zeta = by_pitch ? g.pitch_damping_ratio : by_roll ? g.roll_damping_ratio : 0.0;
    out.stiffness[j] = wn * wn;
    out.damping[j] = 2 * zeta * wn;
  }
  return out;
}

// The state at a period's start as the record keeps it: measured and desired posture, every
// coordinate, activations, forces, the disturbances acting.
SimulationFrame observe(const SeatedDynamics& dyn, const PostureMaps& maps, const Scenario& scenario, double t,
                        const Eigen::VectorXd& x) {
  SimulationFrame f;
  f.time = t;
  const Eigen::Vector2d measured = maps.measure * x + Eigen::Vector2d(maps.pitch0, maps.roll0);
  f.pitch = measured[0];
  f.roll = measured[1];
  double pitch_rate = 0, roll_rate = 0;
  scenario.desired_at(t, f.desired_pitch, f.desired_roll, pitch_rate, roll_rate);
  f.coordinates = dyn.coordinates();
  f.activation = dyn.activation();
  f.muscle_force = dyn.muscle_force();
  f.seat_acceleration = scenario.seat_acceleration_at(t);
  f.shoulder_push = scenario.shoulder_push_at(t);
  return f;
}

// The scenario's (forward, up, right) as columns in the model's ground: up against the seat's
// gravity, right the ground's z (the pitch axis the seated tilt turns about), forward = up x right.
Mat3 world_frame(const SeatedSetup& setup) {
  const Vec3 up = -setup.gravity_nominal.normalized();
  const Vec3 right = (Vec3::UnitZ() - Vec3::UnitZ().dot(up) * up).normalized();
  Mat3 world;
  world << up.cross(right), up, right;
  return world;
}

void check_inputs(const ControllerTable& table, const Scenario& scenario, const ClosedLoopSettings& settings) {
  const std::string where = "scenario '" + scenario.name + "': ";
  if (scenario.desired.empty()) throw InputError(where + "no desired posture (at least one waypoint)");
  if (!(scenario.duration > 0.0) || !std::isfinite(scenario.duration))
    throw InputError(where + "the duration must be positive and finite");
  for (std::size_t k = 1; k < scenario.desired.size(); ++k)
    if (!(scenario.desired[k].time > scenario.desired[k - 1].time))
      throw InputError(where + "the desired postures' times must increase");
  if (!(settings.controller_period > 0.0)) throw InputError(where + "the controller period must be positive");
  if (table.channels() == 0) throw InputError(where + "the controller table has no channels");
}

}  // namespace

SimulationResult simulate_closed_loop(const Model& model, const SeatedSetup& setup, const ControllerTable& table,
                                      const Scenario& scenario, const ClosedLoopSettings& settings,
                                      const DynamicsSettings& dynamics, const std::function<void(long, long)>& progress) {
  check_inputs(table, scenario, settings);
  SeatedDynamics dyn(model, setup, table.c, dynamics);
  const RuntimeTable runtime(table);
  const PostureMaps maps = posture_maps(model, setup, dyn);
  const Mat3 world = world_frame(setup);
  const auto channels = static_cast<Eigen::Index>(table.channels());
  Eigen::VectorXd feedforward(channels);
  const auto table_at = [&](double pitch, double roll, bool& outside) {
    trunkfes_controller_lookup lookup;
    trunkfes_controller_excitation(&runtime.get(), pitch / kDeg, roll / kDeg, feedforward.data(), &lookup);
    outside = lookup.status != TRUNKFES_CONTROLLER_INSIDE;
    return feedforward;
  };
  double pitch_d = 0, roll_d = 0, pitch_rate_d = 0, roll_rate_d = 0;
  scenario.desired_at(0.0, pitch_d, roll_d, pitch_rate_d, roll_rate_d);
  bool outside = false;
  dyn.start_at_posture(pitch_d, roll_d, table_at(pitch_d, roll_d, outside));

  const LoopGains gains = loop_gains(maps, settings.gains);
  Eigen::MatrixXd channel_forces;
  Eigen::VectorXd channel_forces_at;
  SimulationResult result;
  double sum_pitch = 0, sum_roll = 0;
  const auto periods = static_cast<long>(std::ceil(scenario.duration / settings.controller_period - 1e-9));
  for (long n = 0; n <= periods; ++n) {
    const double t = std::min(scenario.duration, static_cast<double>(n) * settings.controller_period);
    scenario.desired_at(t, pitch_d, roll_d, pitch_rate_d, roll_rate_d);
    const Eigen::VectorXd x = dyn.dof_angle(), v = dyn.dof_velocity();
    SimulationFrame f = observe(dyn, maps, scenario, t, x);
    // The command: the table at the desired posture, plus the feedback's correction.
    Eigen::VectorXd u = table_at(pitch_d, roll_d, outside);
    f.outside_region = outside;
    if (settings.feedback) {
      // Each DOF's error from the desired posture's DOF angles (the study's posture mapping: its
      // pelvic-lumbar split, no twist) asks for an acceleration back, w^2 e + 2 zeta w e', made a
      // force by the DOFs' mass matrix (closed_loop.hpp).
      std::vector<double> q;
      apply_posture(model, setup.configuration, pitch_d, roll_d, q);
      const Eigen::VectorXd x_d = dyn.dof_angles_of(q);
      const Eigen::VectorXd v_d = maps.direction * Eigen::Vector2d(pitch_rate_d, roll_rate_d);
      const Eigen::VectorXd acceleration = gains.stiffness.cwiseProduct(x_d - x) + gains.damping.cwiseProduct(v_d - v);
      const Eigen::VectorXd force = dyn.dof_mass_matrix() * acceleration;
      // The channels' forces at the desired posture: the same until it moves.
      if (channel_forces_at.size() != x_d.size() || x_d != channel_forces_at) {
        channel_forces = dyn.channel_dof_forces(x_d);
        channel_forces_at = x_d;
      }
      u = allocate_feedback(channel_forces, u, force);
    }
    f.excitation = u.cwiseMax(0.0).cwiseMin(1.0);  // the stimulator saturates
    const double e_pitch = std::abs(pitch_d - f.pitch), e_roll = std::abs(roll_d - f.roll);
    result.max_pitch_error = std::max(result.max_pitch_error, e_pitch);
    result.max_roll_error = std::max(result.max_roll_error, e_roll);
    sum_pitch += e_pitch * e_pitch;
    sum_roll += e_roll * e_roll;
    result.frames.push_back(f);
    if (e_pitch > settings.fall_limit || e_roll > settings.fall_limit) {
      result.fell = true;
      result.fell_at = t;
      break;
    }
    if (progress) progress(n, periods);
    if (n == periods) break;
    DynamicsInput input;
    input.excitation = f.excitation;
    input.seat_acceleration = world * f.seat_acceleration;
    input.shoulder_force = world * f.shoulder_push;
    dyn.advance(std::min(scenario.duration, t + settings.controller_period) - t, input);
  }
  for (const SimulationFrame& f : result.frames) {
    if (!f.outside_region) continue;
    if (result.frames_outside_region++ == 0) result.first_outside_region_at = f.time;
  }
  const auto frames = static_cast<double>(result.frames.size());
  result.rms_pitch_error = std::sqrt(sum_pitch / frames);
  result.rms_roll_error = std::sqrt(sum_roll / frames);
  return result;
}

DynamicsSettings dynamics_settings(const SimulationSettings& simulation) {
  DynamicsSettings dynamics;
  dynamics.dof_damping = simulation.dof_damping;
  dynamics.activation_time = simulation.activation_time;
  dynamics.deactivation_time = simulation.deactivation_time;
  dynamics.coupled_levels = simulation.rigid_coupled_levels ? CoupledLevels::Rigid : CoupledLevels::Tissue;
  return dynamics;
}

SimulationSize simulation_size(const Model& model, const Case& c, const Scenario& scenario, const ClosedLoopSettings& settings) {
  SimulationSize z;
  z.periods = settings.controller_period > 0 && scenario.duration > 0
                  ? static_cast<long>(std::ceil(scenario.duration / settings.controller_period - 1e-9))
                  : 0;
  double muscles = 0;
  for (const Channel& ch : c.channels) muscles += static_cast<double>(ch.muscles.size());
  const double frames = static_cast<double>(z.periods + 1), coordinates = static_cast<double>(model.coordinates.size());
  const double channels = static_cast<double>(c.channels.size());
  // A frame: its fixed part, the coordinates and three vectors (each a heap block); its rows of
  // the motion, excitations, activations and forces (about 18 characters a number), built as text
  // before each file is written.
  const double numbers = coordinates + 2 * channels + 2 * muscles + 12;
  z.memory_bytes =
      frames * (sizeof(SimulationFrame) + 8.0 * (coordinates + 2 * channels + muscles) + 4 * 16.0 + 2 * 18.0 * numbers);
  z.disk_bytes = frames * 18.0 * numbers + 0.5e6;  // and the figures
  return z;
}

double measure_seconds_per_period(const Model& model, const SeatedSetup& setup, const Case& c, const ClosedLoopSettings& settings,
                                  const DynamicsSettings& dynamics) {
  SeatedDynamics dyn(model, setup, c, dynamics);
  dyn.start_at_posture(0.0, 0.0);
  constexpr int kPeriods = 5;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kPeriods; ++k) dyn.advance(settings.controller_period, DynamicsInput{});
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kPeriods;
}

}  // namespace trunkfes
