#include "study/seated_statics.hpp"

#include <glpk.h>

#include <cmath>
#include <stdexcept>

namespace trunkfes {
namespace {

int coordinate_or_throw(const Model& m, const std::string& n) {
  const int c = m.find_coordinate(n);
  if (c < 0) throw std::invalid_argument(m.source_file + ": no coordinate '" + n + "'");
  return c;
}

// Largest L >= 0 with A u + L g = tau, 0 <= u <= 1 (GLPK primal simplex).
// Returns -1 when even L = 0 is infeasible, +inf when unbounded.
double max_load_lp(const Eigen::MatrixXd& A, const Eigen::VectorXd& g, const Eigen::VectorXd& tau) {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_rows(lp, m);
  glp_add_cols(lp, n + 1);
  for (int i = 0; i < m; ++i) glp_set_row_bnds(lp, i + 1, GLP_FX, tau[i], tau[i]);
  for (int j = 0; j < n; ++j) glp_set_col_bnds(lp, j + 1, GLP_DB, 0.0, 1.0);
  glp_set_col_bnds(lp, n + 1, GLP_LO, 0.0, 0.0);
  glp_set_obj_coef(lp, n + 1, 1.0);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j)
      if (A(i, j) != 0.0) {
        ia.push_back(i + 1);
        ja.push_back(j + 1);
        ar.push_back(A(i, j));
      }
    if (g[i] != 0.0) {
      ia.push_back(i + 1);
      ja.push_back(n + 1);
      ar.push_back(g[i]);
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  parm.it_lim = 100000;  // a guard: these LPs take a few dozen iterations
  const int rc = glp_simplex(lp, &parm);
  double L = -1.0;
  const int status = rc == 0 ? glp_get_status(lp) : GLP_UNDEF;
  if (status == GLP_OPT) L = glp_get_obj_val(lp);
  else if (status == GLP_UNBND) L = std::numeric_limits<double>::infinity();
  glp_delete_prob(lp);
  return L;
}

}  // namespace

SeatedSetup make_seated_setup(const Model& model, const SeatedPostureSettings& posture, const SubjectSettings& subject,
                              const std::vector<std::string>& femur_angle, const std::vector<std::string>& knee_flexion,
                              const std::vector<std::string>& hand_frames) {
  SeatedSetup s;
  s.posture = make_seated_posture_map(model, posture);
  s.subject = subject;
  for (const auto& n : femur_angle) s.femur_angle.push_back(coordinate_or_throw(model, n));
  for (const auto& n : knee_flexion) s.knee_flexion.push_back(coordinate_or_throw(model, n));
  for (const auto& f : hand_frames) {
    const int i = model.find_frame(f);
    if (i < 0) throw std::invalid_argument(model.source_file + ": no frame '" + f + "' for the hand load");
    s.hand_frames.push_back(i);
  }
  s.dofs = {s.posture.pelvic_pitch, s.posture.lumbar_flexion, s.posture.lumbar_lateral_bending,
            s.posture.lumbar_axial_rotation};
  // The coupled lumbar levels: joints whose three coordinates follow the L5-S1 ones.
  for (const Joint& j : model.joints) {
    if (j.coordinates.size() != 3) continue;
    SeatedSetup::Level level{j.name, {-1, -1, -1}};
    for (int c : j.coordinates) {
      const int cp = model.coordinates[c].coupler;
      if (cp < 0) continue;
      const int ind = model.couplers[cp].independent;
      for (int a = 0; a < 3; ++a)
        if (ind == s.dofs[1 + a]) level.coordinate[a] = c;
    }
    if (level.coordinate[0] >= 0 && level.coordinate[1] >= 0 && level.coordinate[2] >= 0) s.coupled_levels.push_back(level);
  }
  return s;
}

ChannelQp channels_that_pull(const SeatedWorkspace& ws) {
  ChannelQp qp;
  for (Eigen::Index k = 0; k < ws.D.size(); ++k)
    if (ws.D[k] > 0.0) qp.used.push_back(static_cast<int>(k));
  qp.A.resize(ws.A.rows(), static_cast<Eigen::Index>(qp.used.size()));
  qp.D.resize(static_cast<Eigen::Index>(qp.used.size()));
  for (std::size_t k = 0; k < qp.used.size(); ++k) {
    qp.A.col(static_cast<Eigen::Index>(k)) = ws.A.col(qp.used[k]);
    qp.D[static_cast<Eigen::Index>(k)] = ws.D[qp.used[k]];
  }
  return qp;
}

PostureSolution solve_posture(const Model& model, const SeatedSetup& s, const Case& c, double pitch, double roll,
                              SeatedWorkspace& ws, bool with_load) {
  PostureSolution sol;
  sol.trunk_pitch = pitch;
  sol.trunk_roll = roll;
  std::vector<double>& q = ws.pose.kin.q;
  q = model.default_coordinates();
  for (int f : s.femur_angle) q[f] = s.subject.femur_angle_rad;
  for (int k : s.knee_flexion) q[k] = s.subject.knee_flexion_rad;
  apply_posture(model, s.posture, pitch, roll, q);
  evaluate_pose(model, ws.pose);

  // Required active moments about each free DOF, that DOF alone (joint level).
  const double hip = s.subject.femur_angle_rad + q[s.posture.pelvic_pitch];
  const double knee = s.knee_flexion.empty() ? s.subject.knee_flexion_rad : q[s.knee_flexion.front()];
  const auto& L5 = s.subject.lumbosacral;
  sol.passive_moment << s.subject.hip.moment(hip, knee),  // a flexing hip moment pitches the pelvis forward
      L5.flexion.moment(q[s.dofs[1]]), L5.lateral_bend.moment(q[s.dofs[2]]), L5.axial_twist.moment(q[s.dofs[3]]);
  for (int j = 0; j < 4; ++j) sol.gravity_moment[j] = ws.pose.gravity_partial[s.dofs[j]];
  sol.required_moment = -(sol.gravity_moment + sol.passive_moment);

  // One column per channel: the moments of its muscles at full stimulation.
  const int nc = static_cast<int>(c.channels.size());
  const double sf = s.subject.stimulated_force_factor;
  ws.A.setZero(4, nc);
  ws.D.setZero(nc);
  std::vector<double> fmax_active(model.muscles.size(), 0.0);
  for (int k = 0; k < nc; ++k)
    for (int i : c.channels[k].muscles) {
      const MusculotendonState st = musculotendon_state(model.muscles[i], ws.pose.geometry.length[i]);
      fmax_active[i] = sf * st.max_active_force;
      const double ratio = fmax_active[i] / model.muscles[i].max_isometric_force;  // F / Fmax at full stimulation
      ws.D[k] += 2.0 * ratio * ratio;
      for (int j = 0; j < 4; ++j) ws.A(j, k) += ws.pose.geometry.moment_arm(i, s.dofs[j]) * fmax_active[i];
    }
  // Moment arms of muscles that do not cross a DOF come out as round-off (1e-15 m); they are zeros.
  const double tiny = 1e-12 * std::max(1.0, ws.A.cwiseAbs().maxCoeff());
  ws.A = ws.A.unaryExpr([tiny](double v) { return std::abs(v) < tiny ? 0.0 : v; });
  const ChannelQp qp = channels_that_pull(ws);
  const std::vector<int>& used = qp.used;
  const Eigen::MatrixXd& A = qp.A;
  const QpResult r = solve_qp(qp.D, A, sol.required_moment, ws.qp);
  sol.feasible = r.status == QpStatus::Optimal;
  sol.inconsistent_rows = r.inconsistent_rows;
  sol.excitation = Eigen::VectorXd::Zero(nc);
  sol.force = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.muscles.size()));
  if (sol.feasible) {
    for (std::size_t k = 0; k < used.size(); ++k) sol.excitation[used[k]] = r.u[static_cast<Eigen::Index>(k)];
    for (int k = 0; k < nc; ++k) {
      if (sol.excitation[k] >= 1.0 - 1e-9) sol.at_upper_bound.push_back(k);
      else if (sol.excitation[k] <= 1e-12) sol.at_lower_bound.push_back(k);
      for (int i : c.channels[k].muscles) sol.force[i] = sol.excitation[k] * fmax_active[i];
    }
    sol.objective = r.objective;
    // Constraint moments: what passive tissue at each coupled level must supply for equilibrium.
    const auto nl = static_cast<Eigen::Index>(s.coupled_levels.size());
    sol.constraint_moment.setZero(nl, 3);
    sol.constraint_passive.setZero(nl, 3);
    const NeutralZoneStiffness* stiff[3] = {&L5.flexion, &L5.lateral_bend, &L5.axial_twist};
    for (Eigen::Index l = 0; l < nl; ++l)
      for (int a = 0; a < 3; ++a) {
        const int coord = s.coupled_levels[l].coordinate[a];
        double muscle = 0.0;
        for (Eigen::Index i = 0; i < sol.force.size(); ++i) muscle += ws.pose.geometry.moment_arm(i, coord) * sol.force[i];
        sol.constraint_moment(l, a) = -(ws.pose.gravity_partial[coord] + muscle);
        sol.constraint_passive(l, a) = stiff[a]->moment(q[coord]);
      }
  }
  if (with_load && sol.feasible) {
    // Generalized force on the DOFs of 1 N downwards, shared by the hands.
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    const double share = s.hand_frames.empty() ? 0.0 : 1.0 / static_cast<double>(s.hand_frames.size());
    for (int h : s.hand_frames) {
      const Frame& f = model.frames[h];
      const Vec3 x = ws.pose.kin.body_in_ground[f.body].apply(f.pose.p);
      const Eigen::VectorXd Q = point_force_generalized_force(ws.pose.kin, f.body, x, Vec3(0, -share, 0));
      for (int j = 0; j < 4; ++j) g[j] += Q[s.dofs[j]];
    }
    // The load adds its moment to gravity's: A u = -(G + P + L g) = required - L g.
    const double L = max_load_lp(A, g, sol.required_moment);
    sol.max_load_unbounded = std::isinf(L);
    sol.max_load = std::max(0.0, L);
  }
  return sol;
}

}  // namespace trunkfes
