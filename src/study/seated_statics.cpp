#include <trunkfes/study/seated_statics.hpp>

#include <trunkfes/model/buffers.hpp>
#include <trunkfes/optimization/recruitment.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <trunkfes/model/error.hpp>

namespace trunkfes {
namespace {}  // namespace

PassiveModel passive_model_by_name(const std::string& n) {
  if (n == "none") return PassiveModel::None;
  if (n == "hip") return PassiveModel::Hip;
  if (n == "lumbosacral_flexion") return PassiveModel::LumbosacralFlexion;
  if (n == "lumbosacral_lateral_bend") return PassiveModel::LumbosacralLateralBend;
  if (n == "lumbosacral_axial_twist") return PassiveModel::LumbosacralAxialTwist;
  throw InputError("unknown passive model '" + n +
                   "' (expected none, hip, lumbosacral_flexion, lumbosacral_lateral_bend or lumbosacral_axial_twist)");
}

namespace {

// The seat's orientation and gravity at the nominal posture (pelvic tilt included), into s.
void set_nominal_seat_orientation_and_gravity(const Model& model, SeatedSetup& s) {
  KinematicsWorkspace kin = make_kinematics_workspace(model);
  apply_posture(model, s.configuration, 0.0, 0.0, kin.q);
  compute_kinematics(model, kin, KinematicsLevel::Poses);
  s.seat_orientation_nominal = kin.body_in_ground[s.seat_body].R;
  s.gravity_nominal = model.gravity;
  if (s.configuration.pelvic_tilt != 0.0) {
    // The pelvic pitch axis in ground: the relative rotation seat -> pelvis for a small pelvic pitch.
    const auto& pitch = s.configuration.pelvic_pitch;
    const int pelvis =
        model.joints[static_cast<std::size_t>(model.coordinates[static_cast<std::size_t>(pitch.move.front().first)].joint)]
            .child_body;
    auto relative = [&](double angle) {
      KinematicsWorkspace k = make_kinematics_workspace(model);
      apply_posture(model, s.configuration, 0.0, 0.0, k.q);
      set_posture_angle(model, pitch, pitch.sum.of(k.q) + angle, k.q);
      compute_kinematics(model, k, KinematicsLevel::Poses);
      return Mat3(k.body_in_ground[s.seat_body].R.transpose() * k.body_in_ground[pelvis].R);
    };
    constexpr double h = 1e-4;
    const Eigen::AngleAxisd turn(Mat3(relative(h) * relative(-h).transpose()));
    const Vec3 axis = s.seat_orientation_nominal * (turn.angle() >= 0 ? turn.axis() : Vec3(-turn.axis()));
    // A posterior tilt by t turns the body by -t about the pitch axis: gravity, seen from the
    // body, turns by +t.
    s.gravity_nominal = Eigen::AngleAxisd(s.configuration.pelvic_tilt, axis.normalized()) * model.gravity;
  }
}

std::vector<SeatedSetup::LoadPoint> hand_load_points(const Model& model, const SeatedSetupSettings& settings) {
  std::vector<SeatedSetup::LoadPoint> points;
  for (const std::string& p : settings.hand_load_points) {
    const int f = model.find_frame(p);
    if (f >= 0)
      points.push_back({model.frames[f].body, model.frames[f].pose.p});
    else if (const int b = model.find_body(p); b > 0)
      points.push_back({b, Vec3::Zero()});
    else
      throw InputError(model.source_file + ": hand_load_points: no frame or body '" + p + "'");
  }
  return points;
}

std::vector<EquilibriumDof> equilibrium_dofs(const Model& model, const SeatedSetupSettings& settings) {
  std::vector<EquilibriumDof> dofs;
  if (settings.equilibrium.empty()) throw InputError(model.source_file + ": no equilibrium DOFs given");
  auto resolve = [&](const CoordinateWeights& w, const std::string& role) { return resolve_coordinates(model, w, role); };
  for (const auto& d : settings.equilibrium) {
    EquilibriumDof dof;
    dof.name = d.name;
    const std::string role = "equilibrium DOF '" + d.name + "'";
    dof.direction = resolve(d.direction, role + " direction");
    if (dof.direction.terms.empty()) throw InputError(model.source_file + ": " + role + ": empty direction");
    try {
      dof.passive = passive_model_by_name(d.passive);
    } catch (const InputError& e) {
      throw InputError(model.source_file + ": " + role + ": " + e.what());
    }
    dof.hip_flexion = resolve(d.hip_flexion, role + " hip_flexion");
    dof.knee_flexion = resolve(d.knee_flexion, role + " knee_flexion");
    if (dof.passive == PassiveModel::Hip && dof.hip_flexion.terms.empty())
      throw InputError(model.source_file + ": " + role + ": the hip passive model needs 'hip_flexion'");
    dofs.push_back(dof);
  }
  return dofs;
}

// The coupled lumbar levels: joints of three coordinates, one coupled to each of
// the three lumbosacral DOFs' coordinates (DOFs of one coordinate each).
std::vector<SeatedSetup::Level> coupled_lumbar_levels(const Model& model, const std::vector<EquilibriumDof>& dofs) {
  std::vector<SeatedSetup::Level> levels;
  int axis_coordinate[3] = {-1, -1, -1};
  double axis_sign[3] = {1, 1, 1};
  for (const EquilibriumDof& d : dofs) {
    const int a = d.passive == PassiveModel::LumbosacralFlexion       ? 0
                  : d.passive == PassiveModel::LumbosacralLateralBend ? 1
                  : d.passive == PassiveModel::LumbosacralAxialTwist  ? 2
                                                                      : -1;
    if (a >= 0 && d.direction.terms.size() == 1) {
      axis_coordinate[a] = d.direction.terms[0].first;
      axis_sign[a] = d.direction.terms[0].second;
    }
  }
  for (const Joint& j : model.joints) {
    if (j.coordinates.size() != 3) continue;  // an intervertebral joint: three rotations
    SeatedSetup::Level level{j.name, {-1, -1, -1}, {axis_sign[0], axis_sign[1], axis_sign[2]}};
    for (int c : j.coordinates) {
      const int cp = model.coordinates[c].coupler;
      if (cp < 0) continue;
      for (int a = 0; a < 3; ++a)
        if (axis_coordinate[a] >= 0 && model.couplers[cp].independent == axis_coordinate[a]) level.coordinate[a] = c;
    }
    if (level.coordinate[0] >= 0 && level.coordinate[1] >= 0 && level.coordinate[2] >= 0) levels.push_back(level);
  }
  return levels;
}

}  // namespace

SeatedSetup make_seated_setup(const Model& model, const SeatedSetupSettings& settings, const SubjectSettings& subject) {
  SeatedSetup s;
  s.subject = subject;
  s.configuration = make_seated_configuration(model, settings.configuration, subject.femur_angle_rad, subject.knee_flexion_rad);
  s.seat_body = model.find_body(settings.seat_body);
  if (s.seat_body < 0) throw InputError(model.source_file + ": seat_body: the model has no body '" + settings.seat_body + "'");
  set_nominal_seat_orientation_and_gravity(model, s);
  s.hand_points = hand_load_points(model, settings);
  s.dofs = equilibrium_dofs(model, settings);
  s.coupled_levels = coupled_lumbar_levels(model, s.dofs);
  return s;
}

// Gravity as the seat sees it: fixed in the seat body's frame.
Vec3 seat_gravity(const Model&, const SeatedSetup& s, const KinematicsWorkspace& kin) {
  if (s.seat_body == 0) return s.gravity_nominal;
  return kin.body_in_ground[s.seat_body].R * s.seat_orientation_nominal.transpose() * s.gravity_nominal;
}

Vec3 nominal_seat_gravity(const Model&, const SeatedSetup& setup) { return setup.gravity_nominal; }

void seated_gravity_joint_level(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin,
                                const Eigen::VectorXd& gravity_joint_level, const Vec3& pose_gravity, Eigen::VectorXd& Q) {
  const Vec3 g = seat_gravity(model, s, kin);
  if ((g - pose_gravity).norm() <= 1e-12 * g.norm())
    Q = gravity_joint_level;
  else
    gravity_generalized_force(model, kin, g, Q);
  if (s.seat_body != 0) {
    // Relative to the seat: minus the generalized force of the whole weight acting
    // at the seat-fixed point where the centre of mass is (what moving the seat alone does).
    double mass = 0.0;
    Vec3 moment = Vec3::Zero();
    for (std::size_t b = 1; b < model.bodies.size(); ++b) {
      mass += model.bodies[b].mass;
      moment += model.bodies[b].mass * kin.body_in_ground[b].apply(model.bodies[b].mass_center);
    }
    if (mass > 0.0) add_point_force_generalized_force(model, kin, s.seat_body, moment / mass, mass * g, -1.0, Q);
  }
}

void seated_gravity_moment(const SeatedSetup& s, const Eigen::VectorXd& Q, Eigen::VectorXd& out) {
  out.resize(static_cast<Eigen::Index>(s.dofs.size()));
  for (std::size_t j = 0; j < s.dofs.size(); ++j) out[static_cast<Eigen::Index>(j)] = s.dofs[j].direction.of(Q);
}

void seated_hand_load_moment(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin, Eigen::VectorXd& Q,
                             Eigen::VectorXd& moment) {
  const Vec3 g = seat_gravity(model, s, kin);
  seated_hand_force_moment(model, s, kin, g / g.norm(), Q, moment);
}

void seated_hand_force_moment(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin, const Vec3& direction,
                              Eigen::VectorXd& Q, Eigen::VectorXd& moment) {
  const auto n = static_cast<Eigen::Index>(s.dofs.size());
  resize_buffer(moment, n).setZero();
  if (s.hand_points.empty()) return;
  const Vec3 F = direction / static_cast<double>(s.hand_points.size());
  for (const auto& h : s.hand_points) {
    const Vec3 x = kin.body_in_ground[h.body].apply(h.point);
    resize_buffer(Q, kin.coordinate_jacobian.cols()).setZero();
    add_point_force_generalized_force(model, kin, h.body, x, F, 1.0, Q);
    if (s.seat_body != 0) add_point_force_generalized_force(model, kin, s.seat_body, x, F, -1.0, Q);
    for (Eigen::Index j = 0; j < n; ++j) moment[j] += s.dofs[static_cast<std::size_t>(j)].direction.of(Q);
  }
}

Eigen::VectorXd seated_hand_load_moment(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin) {
  Eigen::VectorXd Q, moment;
  seated_hand_load_moment(model, s, kin, Q, moment);
  return moment;
}

int equilibrium_dof_index(const Model& model, const SeatedSetup& s, PassiveModel passive) {
  for (std::size_t j = 0; j < s.dofs.size(); ++j)
    if (s.dofs[j].passive == passive) return static_cast<int>(j);
  throw InputError(model.source_file + ": the seated setup has no equilibrium DOF with the passive model this needs");
}

double dof_moment_arm(const MuscleGeometryWorkspace& geometry, const EquilibriumDof& dof, int muscle) {
  double r = 0.0;
  for (const auto& [k, w] : dof.direction.terms) r += w * geometry.moment_arm(muscle, k);
  return r;
}

void muscle_capacity(const Model& model, const SeatedSetup& s, const PoseWorkspace& pose, const std::vector<int>* muscles,
                     MuscleCapacity& cap) {
  const auto nd = static_cast<Eigen::Index>(s.dofs.size());
  const std::size_t nm = model.muscles.size();
  cap.max_active_force.resize(nm);
  cap.weight.resize(nm);
  resize_buffer(cap.moment, nd, static_cast<Eigen::Index>(nm));
  const double sf = s.subject.stimulated_force_factor;
  auto one = [&](int i) {
    const MusculotendonState st = musculotendon_state(model.muscles[static_cast<std::size_t>(i)], pose.geometry.length[i]);
    const double fmax = sf * st.max_active_force;
    cap.max_active_force[static_cast<std::size_t>(i)] = fmax;
    const double ratio = fmax / model.muscles[static_cast<std::size_t>(i)].max_isometric_force;  // F / Fmax at full stimulation
    cap.weight[static_cast<std::size_t>(i)] = 2.0 * ratio * ratio;
    for (Eigen::Index j = 0; j < nd; ++j)
      cap.moment(j, i) = dof_moment_arm(pose.geometry, s.dofs[static_cast<std::size_t>(j)], i) * fmax;
  };
  if (muscles) {
    for (int i : *muscles) one(i);
  } else {
    for (std::size_t i = 0; i < nm; ++i) one(static_cast<int>(i));
  }
}

void build_channel_qp(const Case& c, const MuscleCapacity& cap, ChannelQp& qp) {
  const Eigen::Index nd = cap.moment.rows();
  // One column per channel: the moments of its muscles at full stimulation.
  const int nc = static_cast<int>(c.channels.size());
  Eigen::MatrixXd& moment = qp.channel_moment;
  resize_buffer(moment, nd, nc).setZero();
  resize_buffer(qp.channel_weight, nc).setZero();
  for (int k = 0; k < nc; ++k)
    for (int i : c.channels[static_cast<std::size_t>(k)].muscles) {
      qp.channel_weight[k] += cap.weight[static_cast<std::size_t>(i)];
      for (Eigen::Index j = 0; j < nd; ++j) moment(j, k) += cap.moment(j, i);
    }
  // Moment arms of muscles that do not cross a DOF come out as round-off (1e-15 m); they are zeros.
  const double tiny =
      1e-12 * std::max(1.0, moment.size() > 0 ? moment.cwiseAbs().maxCoeff() : 0.0);  // maxCoeff of an empty matrix is undefined
  moment = moment.unaryExpr([tiny](double v) { return std::abs(v) < tiny ? 0.0 : v; });
  qp.used.clear();
  for (int k = 0; k < nc; ++k)
    if (qp.channel_weight[k] > 0.0) qp.used.push_back(k);
  const auto nu = static_cast<Eigen::Index>(qp.used.size());
  resize_buffer(qp.A, nd, nu);
  resize_buffer(qp.D, nu);
  for (Eigen::Index k = 0; k < nu; ++k) {
    qp.A.col(k) = moment.col(qp.used[static_cast<std::size_t>(k)]);
    qp.D[k] = qp.channel_weight[qp.used[static_cast<std::size_t>(k)]];
  }
}

double max_hand_load(const Eigen::MatrixXd& A, const Eigen::VectorXd& g, const Eigen::VectorXd& tau, HandLoadLp& lp) {
  const Eigen::Index m = A.rows(), n = A.cols();
  resize_buffer(lp.matrix, m, n + 1);
  lp.matrix.leftCols(n) = A;
  lp.matrix.col(n) = g;
  resize_buffer(lp.cost, n + 1).setZero();
  lp.cost[n] = 1.0;
  resize_buffer(lp.lower, n + 1).setZero();
  resize_buffer(lp.upper, n + 1).setOnes();
  lp.upper[n] = std::numeric_limits<double>::infinity();
  solve_lp(lp.matrix, tau, lp.cost, lp.lower, lp.upper, lp.workspace, lp.result);
  switch (lp.result.status) {
    case LpStatus::Optimal:
      return lp.result.x[n];
    case LpStatus::Unbounded:
      return std::numeric_limits<double>::infinity();
    case LpStatus::Infeasible:
      break;
  }
  return -1.0;
}

double dof_passive_moment(const SeatedSetup& s, const EquilibriumDof& d, const std::vector<double>& q) {
  const auto& L5 = s.subject.lumbosacral;
  const double angle = d.direction.of(q);
  switch (d.passive) {
    case PassiveModel::None:
      return 0.0;
    // A flexing hip moment pitches the pelvis forward.
    case PassiveModel::Hip:
      return s.subject.hip.moment(d.hip_flexion.of(q), d.knee_flexion.of(q));
    case PassiveModel::LumbosacralFlexion:
      return L5.flexion.moment(angle);
    case PassiveModel::LumbosacralLateralBend:
      return L5.lateral_bend.moment(angle);
    case PassiveModel::LumbosacralAxialTwist:
      return L5.axial_twist.moment(angle);
  }
  return 0.0;
}

double dof_passive_energy(const SeatedSetup& s, const EquilibriumDof& d, const std::vector<double>& q) {
  const auto& L5 = s.subject.lumbosacral;
  const double angle = d.direction.of(q);
  switch (d.passive) {
    case PassiveModel::None:
      return 0.0;
    case PassiveModel::Hip: {
      // The hip moment acts about the DOF angle theta = w q_k, the hip energy is E(hip flexion):
      // with d(hip)/d(theta) = w_hip / w, -d/d(theta) of E w / w_hip is the moment.
      if (d.direction.terms.size() != 1) return 0.0;
      const auto [k, w] = d.direction.terms[0];
      double w_hip = 0.0;
      for (const auto& [kh, wh] : d.hip_flexion.terms)
        if (kh == k) w_hip += wh;
      return w_hip == 0.0 ? 0.0 : s.subject.hip.energy(d.hip_flexion.of(q), d.knee_flexion.of(q)) * w / w_hip;
    }
    case PassiveModel::LumbosacralFlexion:
      return L5.flexion.energy(angle);
    case PassiveModel::LumbosacralLateralBend:
      return L5.lateral_bend.energy(angle);
    case PassiveModel::LumbosacralAxialTwist:
      return L5.axial_twist.energy(angle);
  }
  return 0.0;
}

void evaluate_seated_posture(const Model& model, const SeatedSetup& s, double pitch, double roll, SeatedWorkspace& ws,
                             PostureSolution& sol) {
  sol.trunk_pitch = pitch;
  sol.trunk_roll = roll;
  std::vector<double>& q = ws.pose.kin.q;
  apply_posture(model, s.configuration, pitch, roll, q);
  // No answer for a posture the model does not cover (NaN or out-of-range
  // angles; a NaN angle would leave apply_posture's coordinates at nominal).
  if (!std::isfinite(pitch) || !std::isfinite(roll) || coordinate_out_of_range(model, q) >= 0)
    throw InputError(posture_range_error(model, s.configuration, pitch, roll));
  // A seat fixed in ground sees one gravity: evaluate the pose with it (no second gravity pass).
  ws.pose.gravity = s.seat_body == 0 ? s.gravity_nominal : model.gravity;
  evaluate_pose_joint_level(model, ws.pose);
  // What every muscle can do here: each case's QP is built from it.
  muscle_capacity(model, s, ws.pose, nullptr, ws.capacity);

  // Required active moments about each equilibrium DOF, that DOF alone (joint level).
  const auto nd = static_cast<Eigen::Index>(s.dofs.size());
  resize_buffer(sol.passive_moment, nd).setZero();
  for (Eigen::Index j = 0; j < nd; ++j) sol.passive_moment[j] = dof_passive_moment(s, s.dofs[static_cast<std::size_t>(j)], q);
  seated_gravity_joint_level(model, s, ws.pose.kin, ws.pose.gravity_joint_level, ws.pose.gravity, ws.gravity);
  seated_gravity_moment(s, ws.gravity, sol.gravity_moment);
  sol.required_moment = -(sol.gravity_moment + sol.passive_moment);
}

std::string feasible_solution_error(const Eigen::MatrixXd& A, const Eigen::VectorXd& u, const Eigen::VectorXd& b) {
  // Checked on every feasible answer: no allocation unless it fails.
  for (Eigen::Index k = 0; k < u.size(); ++k)
    if (!(u[k] >= -kExcitationSlack && u[k] <= 1.0 + kExcitationSlack)) {
      std::ostringstream os;
      os << "has excitation " << u[k] << " on channel " << k << " (must be finite, in [0, 1])";
      return os.str();
    }
  const double tolerance = kMomentTolerance * std::max(1.0, b.lpNorm<Eigen::Infinity>());
  for (Eigen::Index j = 0; j < A.rows(); ++j) {
    const double residual = A.row(j).dot(u) - b[j];
    if (!(std::abs(residual) <= tolerance)) {
      std::ostringstream os;
      os << "misses the moment about DOF " << j << " by " << residual << " N m (tolerance " << tolerance << ")";
      return os.str();
    }
  }
  return "";
}

PostureSolution solve_posture(const Model& model, const SeatedSetup& s, const Case& c, double pitch, double roll,
                              SeatedWorkspace& ws, HandLoad load) {
  PostureSolution sol;
  evaluate_seated_posture(model, s, pitch, roll, ws, sol);
  solve_evaluated_posture(model, s, c, ws, sol, load);
  return sol;
}

namespace {

std::string where(const Case& c, const PostureSolution& evaluated) {
  std::ostringstream os;
  os << "case " << c.id << " at trunk pitch " << degrees_of(evaluated.trunk_pitch) << " deg, roll "
     << degrees_of(evaluated.trunk_roll) << " deg";
  return os.str();
}

// A criterion other than the QP's sum of squares, on a posture the QP holds: its excitations and
// objective replace the QP's in ws.qp_result (the same feasible set: recruitment.hpp).
void apply_criterion(RecruitmentCriterion criterion, const Case& c, const PostureSolution& evaluated, SeatedWorkspace& ws) {
  const ChannelQp& qp = ws.channel_qp;
  QpResult& r = ws.qp_result;
  if (criterion == RecruitmentCriterion::SumOfCubes) {
    // w_k: sum over the channel's muscles of (F/Fmax)^3 at full stimulation (weight = 2 (F/Fmax)^2).
    Eigen::VectorXd& w = ws.criterion_weight;
    resize_buffer(w, qp.D.size());
    for (std::size_t k = 0; k < qp.used.size(); ++k) {
      double sum = 0.0;
      for (int i : c.channels[static_cast<std::size_t>(qp.used[k])].muscles)
        sum += std::pow(0.5 * ws.capacity.weight[static_cast<std::size_t>(i)], 1.5);
      w[static_cast<Eigen::Index>(k)] = sum;
    }
    const CubicResult cubic = solve_sum_of_cubes(w, qp.A, evaluated.required_moment, r.u);
    if (!cubic.certified)
      throw SolverError("internal error: " + where(c, evaluated) + ": the sum-of-cubes solve reached no optimality certificate");
    r.u = cubic.u;
    r.objective = cubic.objective;
  } else {
    const MinMaxResult mm = solve_min_max(qp.D, qp.A, evaluated.required_moment, ws.min_max_lp, ws.qp);
    if (!mm.solved) throw SolverError("internal error: " + where(c, evaluated) + ": the min-max LP found no solution");
    r.u = mm.u;
    r.objective = mm.max_excitation;
  }
}

// The case's QP at the evaluated posture, solved into ws.qp_result (Optimal: feasible), and
// under another criterion that criterion's solution; checked against feasible_solution_error
// before anything reads it.
void solve_case_qp(const Case& c, const PostureSolution& evaluated, SeatedWorkspace& ws,
                   RecruitmentCriterion criterion = RecruitmentCriterion::SumOfSquares) {
  const Eigen::VectorXd& required_moment = evaluated.required_moment;
  ChannelQp& qp = ws.channel_qp;
  build_channel_qp(c, ws.capacity, qp);
  // No channel can pull (or the case has none): no QP to solve (the solver
  // needs a variable); the posture holds only if it asks no active moment.
  QpResult& r = ws.qp_result;
  if (qp.used.empty()) {
    // The scalar answers only: the result's vectors keep their storage (and are not read).
    r.status = required_moment.lpNorm<Eigen::Infinity>() <= kMomentTolerance ? QpStatus::Optimal : QpStatus::Infeasible;
    r.objective = 0.0;
    r.iterations = r.rank = 0;
    r.inconsistent_rows = false;
    return;
  }
  solve_qp(qp.D, qp.A, required_moment, ws.qp, r);
  if (r.status != QpStatus::Optimal) return;
  if (criterion != RecruitmentCriterion::SumOfSquares) apply_criterion(criterion, c, evaluated, ws);
  if (const std::string why = feasible_solution_error(qp.A, r.u, required_moment); !why.empty())
    throw SolverError("internal error: " + where(c, evaluated) + ": the solver reported a solution that " + why);
}

}  // namespace

bool holds_evaluated_posture(const Case& c, const PostureSolution& evaluated, SeatedWorkspace& ws) {
  solve_case_qp(c, evaluated, ws);
  return ws.qp_result.status == QpStatus::Optimal;
}

void solve_evaluated_posture(const Model& model, const SeatedSetup& s, const Case& c, SeatedWorkspace& ws, PostureSolution& sol,
                             HandLoad load) {
  const std::vector<double>& q = ws.pose.kin.q;
  const auto& L5 = s.subject.lumbosacral;
  const int nc = static_cast<int>(c.channels.size());
  const ChannelQp& qp = ws.channel_qp;
  const std::vector<double>& fmax_active = ws.capacity.max_active_force;
  const std::vector<int>& used = qp.used;
  const Eigen::MatrixXd& A = qp.A;
  const QpResult& r = ws.qp_result;
  solve_case_qp(c, sol, ws, s.criterion);
  const bool with_load = load == HandLoad::Maximize && !used.empty();  // no channel to hold a load with
  // Every case result is set here, so that a PostureSolution reused from an earlier solve (of a
  // posture evaluated again) keeps nothing of it.
  sol.feasible = r.status == QpStatus::Optimal;
  sol.inconsistent_rows = r.inconsistent_rows;
  sol.at_upper_bound.clear();
  sol.at_lower_bound.clear();
  sol.objective = 0;
  sol.constraint_moment.setZero(static_cast<Eigen::Index>(s.coupled_levels.size()), 3);
  sol.constraint_passive.setZero(static_cast<Eigen::Index>(s.coupled_levels.size()), 3);
  sol.max_load = 0;
  sol.max_load_unbounded = false;
  resize_buffer(sol.excitation, nc).setZero();
  sol.force.setZero(static_cast<Eigen::Index>(model.muscles.size()));
  if (sol.feasible) {
    // Excitations within the QP's feasibility tolerance of 0 are 0: what is left there (4e-17) is
    // rounding, and the channel is reported off.
    for (std::size_t k = 0; k < used.size(); ++k) {
      const double u = r.u[static_cast<Eigen::Index>(k)];
      sol.excitation[used[k]] = u <= 1e-12 ? 0.0 : u;
    }
    for (int k = 0; k < nc; ++k) {
      if (sol.excitation[k] >= 1.0 - 1e-9)
        sol.at_upper_bound.push_back(k);
      else if (sol.excitation[k] <= 1e-12)
        sol.at_lower_bound.push_back(k);
      for (int i : c.channels[k].muscles) sol.force[i] = sol.excitation[k] * fmax_active[i];
    }
    sol.objective = r.objective;
    // Constraint moments: what passive tissue at each coupled level must supply for equilibrium.
    const auto nl = static_cast<Eigen::Index>(s.coupled_levels.size());
    const NeutralZoneStiffness* stiff[3] = {&L5.flexion, &L5.lateral_bend, &L5.axial_twist};
    for (Eigen::Index l = 0; l < nl; ++l)
      for (int a = 0; a < 3; ++a) {
        const int coord = s.coupled_levels[l].coordinate[a];
        double muscle = 0.0;
        for (Eigen::Index i = 0; i < sol.force.size(); ++i) muscle += ws.pose.geometry.moment_arm(i, coord) * sol.force[i];
        const double sign = s.coupled_levels[l].sign[a];  // in the DOF's sense (e.g. + flexion)
        sol.constraint_moment(l, a) = -sign * (ws.gravity[coord] + muscle);
        sol.constraint_passive(l, a) = stiff[a]->moment(sign * q[coord]);
      }
  }
  if (with_load && sol.feasible) {
    // Generalized force on the DOFs of 1 N downwards, shared by the hands.
    seated_hand_load_moment(model, s, ws.pose.kin, ws.hand_load.generalized_force, ws.hand_load.load_moment);
    // The load adds its moment to gravity's: A u = -(G + P + L g) = required - L g.
    const double L = max_hand_load(A, ws.hand_load.load_moment, sol.required_moment, ws.hand_load);
    sol.max_load_unbounded = std::isinf(L);
    sol.max_load = std::max(0.0, L);
  }
}

}  // namespace trunkfes
