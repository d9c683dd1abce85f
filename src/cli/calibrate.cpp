// `trunkfes calibrate`: the study's [calibration] unknowns scanned against its published targets.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/calibration_outputs.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {
// A target as a table column: "c8 flexi" (the case and the quantity's first letters).
std::string column_label(const CalibrationTarget& t) {
  return "c" + std::to_string(t.case_id) + " " +
         std::string(kCalibrationQuantityNames[static_cast<int>(t.quantity)]).substr(0, 5);
}

void print_scan(const StudyDefinition& study, const CalibrationResult& r) {
  const CalibrationSettings& def = study.calibration;
  std::printf("\nscan (%zu values; every target's result; * met):\n  ", r.scan.size());
  for (const CalibrationUnknown& u : def.unknowns) std::printf("%24s", u.setting.c_str());
  for (const CalibrationTarget& t : def.targets) std::printf(" %9s", column_label(t).c_str());
  std::printf("  met\n");
  // At most about 40 rows on screen (scan.csv has them all), the chosen one always.
  const std::size_t every = std::max<std::size_t>(1, r.scan.size() / 40);
  for (std::size_t i = 0; i < r.scan.size(); ++i) {
    if (i % every != 0 && i != r.chosen) continue;
    const CalibrationPoint& p = r.scan[i];
    std::printf("%s ", i == r.chosen ? ">" : " ");
    for (double u : p.unknowns) std::printf("%24.3g", u);
    for (std::size_t t = 0; t < def.targets.size(); ++t)
      std::printf(" %8.1f%s", p.values[t], target_met(def.targets[t], p.values[t]) ? "*" : " ");
    std::printf(" %4d\n", p.met);
  }
}

void print_findings(const StudyDefinition& study, const CalibrationResult& r, const LoadPointPlacement& load) {
  const CalibrationSettings& def = study.calibration;
  const CalibrationPoint& best = r.scan[r.chosen];
  std::printf("\nsensitivity at the chosen values (change of each target per unit of the setting, over +-delta):\n");
  std::printf("  %-24s %-9s %7s", "setting", "", "delta");
  for (const CalibrationTarget& t : def.targets) std::printf(" %9s", column_label(t).c_str());
  std::printf("\n");
  for (const CalibrationSensitivity& s : r.sensitivity) {
    std::printf("  %-24s %-9s %7.3g", s.setting.c_str(), s.fitted ? "fitted" : "fixed", s.delta);
    for (double e : s.effect) std::printf(" %9.3f", e);
    std::printf("\n");
  }
  std::printf("\nchosen:");
  for (std::size_t u = 0; u < def.unknowns.size(); ++u)
    std::printf(" %s = %g", def.unknowns[u].setting.c_str(), best.unknowns[u]);
  std::printf(
      " (%d of %zu targets met: the most any scanned value meets; then the least sum of (residual/tolerance)^2 over them, "
      "%.2f)\n",
      best.met, def.targets.size(), best.score_met);
  std::printf("  %-28s %9s %9s %9s %9s   admitted alone along %s\n", "target", "published", "model", "residual", "tolerance",
              def.unknowns.front().setting.c_str());
  for (std::size_t t = 0; t < def.targets.size(); ++t) {
    const CalibrationTarget& g = def.targets[t];
    const TargetInterval& iv = r.admitted.front()[t];
    std::printf("  %-28s %9.1f %9.1f %+9.1f %9.1f   ", calibration_target_label(g).c_str(), g.value, best.values[t],
                best.values[t] - g.value, g.tolerance);
    if (iv.admitted == 0)
      std::printf("nowhere in the scan");
    else
      std::printf("%g .. %g", iv.low, iv.high);
    std::printf("%s\n", r.at_grid_edge[t] ? "   (the grid's edge: the model holds at least this)" : "");
  }
  for (std::size_t u = 0; u < def.unknowns.size(); ++u) {
    const TargetInterval& iv = r.all_admitted[u];
    std::printf("every target met along %s: ", def.unknowns[u].setting.c_str());
    if (iv.admitted == 0)
      std::printf("nowhere in the scan\n");
    else
      std::printf("%g .. %g (%d values)\n", iv.low, iv.high, iv.admitted);
    const TargetInterval& most = r.most_admitted[u];
    std::printf("%d targets met (as many as the chosen value) along %s: %g .. %g (%d values)\n", best.met,
                def.unknowns[u].setting.c_str(), most.low, most.high, most.admitted);
  }
  std::printf("cases' feasible postures at the chosen values (%% of case 1's):");
  for (std::size_t c = 0; c < r.cases.size(); ++c) std::printf(" case %d %.1f", r.cases[c], best.feasible_percent[c]);
  std::printf(
      "\nhand load at the nominal posture (gravity frame): %.1f cm ahead of and %.1f cm above the hip axis; "
      "%.1f cm ahead of and %.1f cm above L5-S1\n",
      100 * load.from_hip_axis.x(), 100 * load.from_hip_axis.y(), 100 * load.from_l5s1.x(), 100 * load.from_l5s1.y());
}
}  // namespace

void add_calibrate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "calibrate", "Scan the study's [calibration] unknowns against its published targets: sensitivity, chosen values");
  struct Options {
    std::string file, out = "calibration";
    int threads = 0;
    bool no_figures = false;
  };
  auto o = std::make_shared<Options>();
  add_study_argument(cmd, o->file, "Study file (TOML) with a [calibration] section");
  cmd->add_option("-o,--output", o->out, "Results folder (default: calibration)");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--no-figures", o->no_figures, "Write no figure");
  cmd->callback([o] {
    resolve_study_argument(o->file);
    const StudyDefinition study = read_study_file(o->file);
    if (!study.calibration.present) throw InputError(o->file + ": no [calibration] section: nothing to calibrate");
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    ResultsFolder folder(o->out, {o->file, study.model_path});
    const std::string text = read_text_file(o->file);
    const auto t0 = std::chrono::steady_clock::now();
    const CalibrationResult r = calibrate(model, study, study.calibration, o->threads);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const LoadPointPlacement load =
        nominal_load_point_placement(model, make_study_setup(model, calibrated_study(study, study.calibration, r)));
    write_calibration_outputs(study, r, folder.staging(), text, !o->no_figures);
    folder.commit();
    std::printf("calibrate %s: %zu values x %zu cases in %.1f s -> %s\n", study.name.c_str(), r.scan.size(), r.cases.size(),
                seconds, folder.target().string().c_str());
    print_scan(study, r);
    print_findings(study, r, load);
  });
}

}  // namespace trunkfes::cli
