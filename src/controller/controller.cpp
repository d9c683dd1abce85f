#include <trunkfes/controller/controller.hpp>

#include <omp.h>
#include <algorithm>
#include <cmath>
#include <limits>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/parallel_error.hpp>
#include <trunkfes/model/units.hpp>

namespace trunkfes {

const RecruitmentCurve& ControllerSettings::curve_of(const std::string& channel) const {
  for (const auto& [name, curve] : channels)
    if (name == channel) return curve;
  return recruitment;
}

ControllerTable make_controller_table(const StudyResult& study, std::size_t case_index, const MirrorSymmetry& mirror,
                                      const ControllerSettings& controller) {
  const CaseResult& cr = study.cases.at(case_index);
  ControllerTable t;
  t.c = cr.c;
  t.pitch_deg = study.pitch_deg;
  t.roll_deg = study.roll_deg;
  t.nominal_index = study.nominal_index;
  const std::size_t nodes = t.pitch_deg.size() * t.roll_deg.size(), nc = t.channels();
  std::vector<bool> feasible(nodes);
  for (std::size_t k = 0; k < nodes; ++k) feasible[k] = cr.grid.at(k).feasible;
  const std::vector<bool> region = connected_feasible_region(t.pitch_deg.size(), t.roll_deg.size(), t.nominal_index, feasible);
  t.feasible.assign(feasible.begin(), feasible.end());
  t.region.assign(region.begin(), region.end());
  t.excitation.assign(nodes * nc, 0.0);
  for (std::size_t k = 0; k < nodes; ++k)
    if (region[k])
      for (std::size_t ch = 0; ch < nc; ++ch) t.excitation[k * nc + ch] = cr.grid[k].excitation[static_cast<Eigen::Index>(ch)];
  for (const Channel& ch : t.c.channels) t.recruitment.push_back(controller.curve_of(ch.name));
  // Mirroring needs the grid's one side to start at roll 0: from there -r is +r mirrored.
  t.channel_mirror.resize(nc);
  for (std::size_t ch = 0; ch < nc; ++ch) t.channel_mirror[ch] = static_cast<int>(ch);
  if (t.roll_deg.front() != 0.0 || t.roll_deg.size() < 2) {
    t.mirror_reason = "the grid's roll does not run from 0 to one side";
  } else if (!mirror.symmetric) {
    t.mirror_reason = mirror.reason;
  } else {
    t.mirror_roll = true;
    t.channel_mirror = mirror.channel_mirror.at(case_index);
  }
  return t;
}

trunkfes_recruitment_curve runtime_curve(const RecruitmentCurve& curve) {
  return {curve.shape == RecruitmentShape::Smooth ? TRUNKFES_RECRUITMENT_SMOOTH : TRUNKFES_RECRUITMENT_LINEAR, curve.threshold_us,
          curve.saturation_us};
}

RuntimeTable::RuntimeTable(const ControllerTable& t) {
  for (const Channel& ch : t.c.channels) names_.push_back(ch.name.c_str());
  for (const RecruitmentCurve& curve : t.recruitment) curves_.push_back(runtime_curve(curve));
  auto& r = table_;
  r.format = TRUNKFES_CONTROLLER_FORMAT;
  r.channel_count = static_cast<int>(t.channels());
  r.channel_names = names_.data();
  r.pitch_count = static_cast<int>(t.pitch_deg.size());
  r.roll_count = static_cast<int>(t.roll_deg.size());
  r.pitch_from_deg = t.pitch_deg.front();
  r.pitch_step_deg = t.pitch_deg.size() > 1 ? t.pitch_deg[1] - t.pitch_deg[0] : 1.0;
  r.roll_from_deg = t.roll_deg.front();
  r.roll_step_deg = t.roll_deg.size() > 1 ? t.roll_deg[1] - t.roll_deg[0] : 1.0;
  r.region = t.region.data();
  r.excitation = t.excitation.data();
  r.recruitment = curves_.data();
  r.mirror_roll = t.mirror_roll ? 1 : 0;
  r.channel_mirror = t.channel_mirror.data();
}

namespace {

// One cell's check: the runtime's excitations at the centre against the exact solve there.
void check_cell(const Model& model, const SeatedSetup& setup, const ControllerTable& t, const trunkfes_controller_table& rt,
                std::size_t cell, SeatedWorkspace& ws, PostureSolution& sol, Eigen::VectorXd& u, InterpolationError& e) {
  const std::size_t nc = t.channels();
  const double pitch = e.pitch_deg[cell / (t.roll_deg.size() - 1)], roll = e.roll_deg[cell % (t.roll_deg.size() - 1)];
  trunkfes_controller_excitation(&rt, pitch, roll, u.data(), nullptr);
  evaluate_seated_posture(model, setup, pitch * kDeg, roll * kDeg, ws, sol);
  solve_evaluated_posture(model, setup, t.c, ws, sol, HandLoad::Skip);
  // What the table's excitations leave unbalanced: A u - b over every channel's moments.
  e.moment_residual[cell] = (ws.channel_qp.channel_moment * u - sol.required_moment).lpNorm<Eigen::Infinity>();
  e.exact_feasible[cell] = sol.feasible ? 1 : 0;
  if (!sol.feasible) return;
  double worst = 0;
  for (std::size_t ch = 0; ch < nc; ++ch) {
    const double d = std::abs(u[static_cast<Eigen::Index>(ch)] - sol.excitation[static_cast<Eigen::Index>(ch)]);
    e.error[cell * nc + ch] = d;
    worst = std::max(worst, d);
  }
  e.max_error[cell] = worst;
}

// Per channel and over all: max and RMS of the errors the exact solve defines.
void summarise(const ControllerTable& t, InterpolationError& e) {
  const std::size_t nc = t.channels(), cells = e.checked.size();
  std::vector<double> sum2(nc, 0.0);
  long held = 0;
  e.channel_max.assign(nc, 0.0);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    if (!e.checked[cell]) continue;
    ++e.cells_checked;
    e.max_moment_residual = std::max(e.max_moment_residual, e.moment_residual[cell]);
    if (!e.exact_feasible[cell]) {
      ++e.cells_exact_infeasible;
      continue;
    }
    ++held;
    for (std::size_t ch = 0; ch < nc; ++ch) {
      const double d = e.error[cell * nc + ch];
      e.channel_max[ch] = std::max(e.channel_max[ch], d);
      sum2[ch] += d * d;
    }
  }
  e.channel_rms.assign(nc, 0.0);
  double total2 = 0;
  for (std::size_t ch = 0; ch < nc; ++ch) {
    total2 += sum2[ch];
    e.channel_rms[ch] = held ? std::sqrt(sum2[ch] / static_cast<double>(held)) : 0.0;
    e.max = std::max(e.max, e.channel_max[ch]);
  }
  e.rms = held && nc ? std::sqrt(total2 / static_cast<double>(held * static_cast<long>(nc))) : 0.0;
}

}  // namespace

InterpolationError interpolation_error(const Model& model, const StudyPlan& plan, const ControllerTable& t, int threads) {
  InterpolationError e;
  const std::size_t np = t.pitch_deg.size(), nr = t.roll_deg.size(), nc = t.channels();
  if (np < 2 || nr < 2) return e;  // no cell: nothing is interpolated
  for (std::size_t i = 0; i + 1 < np; ++i) e.pitch_deg.push_back(0.5 * (t.pitch_deg[i] + t.pitch_deg[i + 1]));
  for (std::size_t j = 0; j + 1 < nr; ++j) e.roll_deg.push_back(0.5 * (t.roll_deg[j] + t.roll_deg[j + 1]));
  const std::size_t cells = (np - 1) * (nr - 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.checked.assign(cells, 0);
  e.exact_feasible.assign(cells, 0);
  e.error.assign(cells * nc, nan);
  e.max_error.assign(cells, nan);
  e.moment_residual.assign(cells, nan);
  for (std::size_t i = 0; i + 1 < np; ++i)
    for (std::size_t j = 0; j + 1 < nr; ++j) {
      const std::size_t k = i * nr + j;
      e.checked[i * (nr - 1) + j] = t.region[k] && t.region[k + 1] && t.region[k + nr] && t.region[k + nr + 1];
    }
  const RuntimeTable runtime(t);
  ParallelError error;
  const int team = threads > 0 ? threads : omp_get_max_threads();
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(team, model);
  std::vector<PostureSolution> solutions(workspaces.size());
  std::vector<Eigen::VectorXd> excitations(workspaces.size(), Eigen::VectorXd(static_cast<Eigen::Index>(nc)));
#pragma omp parallel num_threads(team)
  {
    const auto thread = static_cast<std::size_t>(omp_get_thread_num());
    SeatedWorkspace& ws = workspaces[thread];
    PostureSolution& sol = solutions[thread];
    Eigen::VectorXd& u = excitations[thread];
    // Each cell writes its own slots: the same bytes whatever the team.
#pragma omp for schedule(dynamic, 16)
    for (long cell = 0; cell < static_cast<long>(cells); ++cell) {
      if (!e.checked[static_cast<std::size_t>(cell)]) continue;
      try {
        check_cell(model, plan.setup, t, runtime.get(), static_cast<std::size_t>(cell), ws, sol, u, e);
      } catch (...) {
        error.record(cell);
      }
    }
  }
  error.rethrow();
  summarise(t, e);
  return e;
}

ControllerSize controller_size(const Model& model, const StudyPlan& study_plan, int case_id) {
  const StudyPlan plan = plan_subset(study_plan, {case_id});
  ControllerSize z;
  const std::size_t pitches = plan.header.pitch_deg.size(), rolls = plan.header.roll_deg.size();
  z.nodes = static_cast<long>(pitches * rolls);
  z.cells = pitches > 1 && rolls > 1 ? static_cast<long>((pitches - 1) * (rolls - 1)) : 0;
  z.channels = static_cast<long>(find_case_result(plan.header, case_id).c.channels.size());
  const double nodes = static_cast<double>(z.nodes), cells = static_cast<double>(z.cells),
               channels = static_cast<double>(z.channels);
  // Every solution of the grid held at once (case 1's and the case's), the table (excitation per
  // node and channel, region flags) and the error per cell; when written, each number of the JSON
  // table and the C header (about 20 characters), the JSON held as a document (about 64 bytes a
  // number) and as text.
  z.memory_bytes = estimated_streaming_bytes(model, plan, z.nodes) + nodes * (8.0 * channels + 2) +
                   cells * (8.0 * channels + 26) + nodes * channels * (64.0 + 3 * 20.0) + 12e6;  // and the figure
  z.disk_bytes =
      nodes * (channels * 100.0 + 50) + cells * 20.0 + 0.2e6;  // per node and channel, the JSON's and the header's text
  return z;
}

ControllerExport export_controller(const Model& model, const StudyPlan& study_plan, const ControllerSettings& settings,
                                   int case_id, int threads, const std::function<void(long, long)>& progress) {
  const StudySettings& study = study_plan.header.study;
  // The table is interpolated bilinearly between grid nodes: a grid of one pitch or one roll has
  // no cell to interpolate in.
  const std::size_t pitches = study_plan.header.pitch_deg.size(), rolls = study_plan.header.roll_deg.size();
  if (pitches < 2 || rolls < 2)
    throw InputError(study.file +
                     ": [grid]: a controller's lookup table interpolates between grid nodes and needs at least "
                     "two pitches and two rolls; the grid has " +
                     std::to_string(pitches) + " pitch and " + std::to_string(rolls) + " roll value" + (rolls == 1 ? "" : "s"));
  const StudyPlan plan = plan_subset(study_plan, {case_id});
  const StudyResult r = run_study(model, plan, threads, progress);
  std::size_t index = 0;
  while (index < r.cases.size() && r.cases[index].c.id != case_id) ++index;
  if (index == r.cases.size()) throw InputError(study.file + ": no case " + std::to_string(case_id));
  if (!r.cases[index].nominal_feasible)
    throw InputError(study.file + ": case " + std::to_string(case_id) +
                     " does not hold the nominal posture (pitch 0, roll 0): it has no region to control in");
  const MirrorSymmetry mirror = check_mirror_symmetry(model, plan);
  ControllerExport out;
  out.study_name = study.name;
  out.table = make_controller_table(r, index, mirror, settings);
  for (const Channel& ch : out.table.c.channels) {
    out.channel_muscles.emplace_back();
    for (int m : ch.muscles) out.channel_muscles.back().push_back(model.muscles[static_cast<std::size_t>(m)].name);
  }
  out.error = interpolation_error(model, plan, out.table, threads);
  return out;
}

}  // namespace trunkfes
