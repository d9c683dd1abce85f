#include <trunkfes/analysis/calibration.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <trunkfes/kinematics/kinematics.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

namespace {
// The study with every unknown set to `values`.
StudySettings with_settings(StudySettings study, const std::vector<CalibrationUnknown>& unknowns,
                            const std::vector<double>& values) {
  for (std::size_t u = 0; u < unknowns.size(); ++u) set_subject_setting(study, unknowns[u].setting, values[u]);
  return study;
}

// Every combination of the unknowns' scanned values, the first unknown slowest.
std::vector<std::vector<double>> scan_values(const std::vector<CalibrationUnknown>& unknowns) {
  std::vector<std::vector<double>> out = {{}};
  for (const CalibrationUnknown& u : unknowns) {
    std::vector<std::vector<double>> next;
    const long n = static_cast<long>(std::floor((u.to - u.from) / u.step + 1e-9)) + 1;
    for (const auto& prefix : out)
      for (long i = 0; i < n; ++i) {
        next.push_back(prefix);
        next.back().push_back(u.from + static_cast<double>(i) * u.step);
      }
    out = std::move(next);
  }
  return out;
}

// The target cases' headline results at one setting of the study.
struct Outcome {
  std::vector<double> values, feasible_percent;
};
Outcome run_targets(const Model& model, const StudySettings& study, const std::vector<CalibrationTarget>& targets,
                    const std::vector<int>& cases, int threads) {
  const StudyResult r = run_study_summaries(model, study, cases, threads);
  Outcome o;
  for (const CalibrationTarget& t : targets) o.values.push_back(headline_value(find_case_result(r, t.case_id), t.quantity));
  for (int id : cases) o.feasible_percent.push_back(find_case_result(r, id).feasible_percent_of_case1);
  return o;
}

CalibrationPoint score_point(const std::vector<CalibrationTarget>& targets, std::vector<double> unknowns, Outcome o) {
  CalibrationPoint p;
  p.unknowns = std::move(unknowns);
  p.all_within = true;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    // A result the model cannot give (NaN: the nominal posture not held) counts as 10 tolerances off.
    const double r = std::isfinite(o.values[t]) ? (o.values[t] - targets[t].value) / targets[t].tolerance : 10.0;
    p.score += r * r;
    if (target_met(targets[t], o.values[t])) {
      ++p.met;
      p.score_met += r * r;
    } else {
      p.all_within = false;
    }
  }
  p.values = std::move(o.values);
  p.feasible_percent = std::move(o.feasible_percent);
  return p;
}

TargetInterval interval_of(const std::vector<double>& x, const std::vector<bool>& within) {
  TargetInterval iv{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), 0};
  for (std::size_t i = 0; i < x.size(); ++i)
    if (within[i]) {
      if (iv.admitted++ == 0) iv.low = x[i];
      iv.high = x[i];
    }
  return iv;
}

// What each target, and all together, admit along unknown u with the others at the chosen values.
void admitted_intervals(const CalibrationSettings& def, CalibrationResult& r) {
  const CalibrationPoint& best = r.scan[r.chosen];
  for (std::size_t u = 0; u < def.unknowns.size(); ++u) {
    std::vector<double> x;
    std::vector<std::vector<bool>> within(def.targets.size());
    std::vector<bool> all, most;
    for (std::size_t i : scan_line(r, u)) {
      const CalibrationPoint& p = r.scan[i];
      x.push_back(p.unknowns[u]);
      for (std::size_t t = 0; t < def.targets.size(); ++t) within[t].push_back(target_met(def.targets[t], p.values[t]));
      all.push_back(p.all_within);
      most.push_back(p.met >= best.met);
    }
    std::vector<TargetInterval> per_target;
    per_target.reserve(within.size());
    for (const auto& w : within) per_target.push_back(interval_of(x, w));
    r.admitted.push_back(per_target);
    r.all_admitted.push_back(interval_of(x, all));
    r.most_admitted.push_back(interval_of(x, most));
  }
}
}  // namespace

std::vector<std::size_t> scan_line(const CalibrationResult& r, std::size_t u) {
  const CalibrationPoint& best = r.scan[r.chosen];
  std::vector<std::size_t> line;
  for (std::size_t i = 0; i < r.scan.size(); ++i) {
    bool on_line = true;
    for (std::size_t v = 0; v < best.unknowns.size(); ++v)
      on_line = on_line && (v == u || r.scan[i].unknowns[v] == best.unknowns[v]);
    if (on_line) line.push_back(i);
  }
  return line;
}

StudySettings calibrated_study(const StudySettings& study, const CalibrationSettings& settings, const CalibrationResult& r) {
  return with_settings(study, settings.unknowns, r.scan[r.chosen].unknowns);
}

double subject_setting(const StudySettings& study, const std::string& name) {
  if (name == "seated_pelvic_tilt_deg") return study.seated.configuration.pelvic_tilt / kDeg;
  if (name == "femur_angle_deg") return study.subject.femur_angle_rad / kDeg;
  if (name == "knee_flexion_deg") return study.subject.knee_flexion_rad / kDeg;
  if (name == "lumbar_to_pelvic_ratio") return study.seated.configuration.lumbar_to_pelvic_ratio;
  if (name == "stimulated_force_factor") return study.subject.stimulated_force_factor;
  throw InputError("no calibration setting '" + name + "'");
}

void set_subject_setting(StudySettings& study, const std::string& name, double value) {
  if (!std::isfinite(value)) throw InputError("calibration setting '" + name + "': not a finite number");
  if (name == "seated_pelvic_tilt_deg") {
    study.seated.configuration.pelvic_tilt = value * kDeg;
  } else if (name == "femur_angle_deg") {
    study.subject.femur_angle_rad = value * kDeg;
  } else if (name == "knee_flexion_deg") {
    study.subject.knee_flexion_rad = value * kDeg;
  } else if (name == "lumbar_to_pelvic_ratio") {
    study.seated.configuration.lumbar_to_pelvic_ratio = value;
  } else if (name == "stimulated_force_factor") {
    study.subject.stimulated_force_factor = value;
  } else {
    throw InputError("no calibration setting '" + name + "'");
  }
}

LoadPointPlacement nominal_load_point_placement(const Model& model, const SeatedSetup& setup) {
  if (setup.hand_points.empty()) throw InputError("the seated setup has no hand load points");
  KinematicsWorkspace kin = make_kinematics_workspace(model);
  apply_posture(model, setup.configuration, 0.0, 0.0, kin.q);
  compute_kinematics(model, kin, KinematicsLevel::Poses);
  const Vec3 up = -nominal_seat_gravity(model, setup).normalized();
  const Vec3 right = Vec3::UnitZ(), forward = up.cross(right).normalized();
  auto joint_centre = [&](PassiveModel passive) {
    const EquilibriumDof& dof = setup.dofs[static_cast<std::size_t>(equilibrium_dof_index(model, setup, passive))];
    const Joint& j = model.joints[static_cast<std::size_t>(model.coordinates[dof.direction.terms.front().first].joint)];
    return kin.body_in_ground[j.parent_body].apply(j.parent_offset.p);
  };
  Vec3 hand = Vec3::Zero();
  for (const auto& p : setup.hand_points) hand += kin.body_in_ground[p.body].apply(p.point);
  hand /= static_cast<double>(setup.hand_points.size());
  auto in_gravity_frame = [&](const Vec3& v) { return Vec3(v.dot(forward), v.dot(up), v.dot(right)); };
  return {in_gravity_frame(hand - joint_centre(PassiveModel::Hip)),
          in_gravity_frame(hand - joint_centre(PassiveModel::LumbosacralFlexion))};
}

bool at_grid_edge(const StudySettings& study, CalibrationQuantity quantity, double value) {
  const std::vector<double> pitch = study.pitch.values_deg(), roll = study.roll.values_deg();
  if (pitch.empty() || roll.empty()) return false;
  double widest_roll = 0;
  for (double v : roll) widest_roll = std::max(widest_roll, std::abs(v));
  return (quantity == CalibrationQuantity::Flexion && value >= pitch.back()) ||
         (quantity == CalibrationQuantity::Extension && value >= -pitch.front()) ||
         (quantity == CalibrationQuantity::LateralBend && value >= widest_roll);
}

double headline_value(const CaseResult& result, CalibrationQuantity quantity) {
  switch (quantity) {
    case CalibrationQuantity::Flexion:
      return result.max_flexion_deg;
    case CalibrationQuantity::Extension:
      return result.max_extension_deg;
    case CalibrationQuantity::LateralBend:
      return result.max_lateral_bend_deg;
    case CalibrationQuantity::LoadAtNominal:
      return result.nominal_feasible ? result.load_at_nominal : std::numeric_limits<double>::quiet_NaN();
    case CalibrationQuantity::FeasiblePercent:
      return result.feasible_percent_of_case1;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

CalibrationResult calibrate(const Model& model, const StudySettings& study, const CalibrationSettings& def, int threads) {
  if (!def.present || def.unknowns.empty() || def.targets.empty())
    throw InputError(study.file + ": no [calibration] section with unknowns and targets");
  CalibrationResult r;
  for (const CalibrationTarget& t : def.targets) r.cases.push_back(t.case_id);
  std::sort(r.cases.begin(), r.cases.end());
  r.cases.erase(std::unique(r.cases.begin(), r.cases.end()), r.cases.end());
  for (const std::vector<double>& values : scan_values(def.unknowns))
    r.scan.push_back(score_point(def.targets, values,
                                 run_targets(model, with_settings(study, def.unknowns, values), def.targets, r.cases, threads)));
  for (std::size_t i = 1; i < r.scan.size(); ++i) {
    const CalibrationPoint &p = r.scan[i], &best = r.scan[r.chosen];
    if (p.met > best.met || (p.met == best.met && p.score_met < best.score_met)) r.chosen = i;
  }
  admitted_intervals(def, r);
  for (std::size_t t = 0; t < def.targets.size(); ++t)
    r.at_grid_edge.push_back(at_grid_edge(study, def.targets[t].quantity, r.scan[r.chosen].values[t]));
  // Sensitivities about the chosen point: the unknowns', then the fixed settings'.
  const StudySettings chosen = calibrated_study(study, def, r);
  auto effect = [&](const std::string& setting, double delta, bool fitted) {
    CalibrationSensitivity s{setting, fitted, delta, {}};
    StudySettings lo = chosen, hi = chosen;
    const double at = subject_setting(chosen, setting);
    set_subject_setting(lo, setting, at - delta);
    set_subject_setting(hi, setting, at + delta);
    const Outcome a = run_targets(model, lo, def.targets, r.cases, threads);
    const Outcome b = run_targets(model, hi, def.targets, r.cases, threads);
    for (std::size_t t = 0; t < def.targets.size(); ++t) s.effect.push_back((b.values[t] - a.values[t]) / (2 * delta));
    r.sensitivity.push_back(std::move(s));
  };
  for (const CalibrationUnknown& u : def.unknowns) effect(u.setting, u.sensitivity_delta, true);
  for (const auto& [setting, delta] : def.confirm) effect(setting, delta, false);
  return r;
}

}  // namespace trunkfes
