// `trunkfes robustness`: the study's cases under uncertain parameters (Monte Carlo), into a results folder.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/robustness_outputs.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"
#include "cli/processes.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {

namespace {
struct RobustnessOptions {
  std::string file, out = "robustness", cases;
  long samples = 0;
  int threads = 0;
  bool force = false, quiet = false;
};

// The run's size, said before it starts (rank 0): a sample of a case costs a QP of that case at
// every posture (the geometry is evaluated once for all samples); refused when it cannot fit,
// unless --force.
void check_robustness_size(const Model& model, const StudyPlan& plan, const StudyDefinition& study, const std::vector<int>& cases,
                           const RobustnessOptions& o, const std::filesystem::path& target) {
  const RobustnessSize z = robustness_size(model, plan, study.robustness, cases, o.samples);
  RunSize size;
  size.what = "robustness " + study.name + ": " + counted(z.cases, "case") + " x " + std::to_string(z.samples) + " samples x " +
              std::to_string(z.postures) + " postures";
  size.threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  const PostureTiming t = measure_posture_timing(model, plan_subset(plan, robustness_cases(study, study.robustness, cases)));
  size.seconds = static_cast<double>(z.postures) *
                 (t.evaluate_seconds + t.qp_seconds * static_cast<double>(z.cases) * static_cast<double>(z.samples)) /
                 size.threads;
  size.memory_bytes = resident_memory_bytes() + z.memory_bytes;
  size.disk_bytes = z.disk_bytes;
  size.smaller = "take fewer --samples or cases, or coarsen the grid";
  check_run_size(size, target, o.force);
}
}  // namespace

void add_robustness(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "robustness", "How sure the answer is: the study's cases under [robustness]'s uncertain parameters (Monte Carlo)");
  auto o = std::make_shared<RobustnessOptions>();
  add_study_argument(cmd, o->file, "Study file (TOML) with a [robustness] section");
  cmd->add_option("-o,--output", o->out, "Results folder (default: robustness)");
  cmd->add_option("--samples", o->samples, "Samples (default: the study file's)")->check(CLI::Range(1L, 10000000L));
  cmd->add_option("--cases", o->cases, "Case ids, e.g. 8,12 (default: [robustness] cases, else the excitation-map cases)");
  cmd->add_flag("--force", o->force, "Run even when the estimate says the run needs more memory or disk than is free");
  cmd->add_flag("--quiet", o->quiet, "No progress reports while it runs");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->callback([o] {
    resolve_study_argument(o->file);
    const Stopwatch clock;
    const StudyDefinition study = read_study_file(o->file);
    if (!study.robustness.present) throw InputError(o->file + ": no [robustness] section: nothing to sample");
    const std::vector<int> cases = o->cases.empty() ? std::vector<int>{} : parse_cases(o->cases, "--cases", study);
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    // Under mpirun every process solves its share of the samples; rank 0 alone writes.
    const ProcessGroup& group = processes();
    std::optional<ResultsFolder> folder;
    open_results_folder_on_rank0(folder, o->out, {o->file, study.model_path});
    const std::string text = read_text_file(o->file);
    const StudyPlan plan = plan_study(model, study, robustness_cases(study, study.robustness, cases));
    on_rank0([&] { check_robustness_size(model, plan, study, cases, *o, folder->target()); }, "start the run");
    const auto progress = progress_reporter("robustness " + study.name, "samples", o->quiet || group.rank != 0);
    const RobustnessResult r = run_share(
        [&] { return run_robustness(model, plan, study.robustness, cases, o->threads, o->samples, sample_share(), progress); });
    if (group.rank != 0) return;
    write_robustness_outputs(r, folder->staging(), text);
    folder->commit();
    std::cout << "robustness " << study.name << ": " << r.cases.size() << (r.cases.size() == 1 ? " case x " : " cases x ")
              << r.samples << " samples x " << r.pitch_deg.size() * r.roll_deg.size() << " postures in " << clock.text();
    if (group.size > 1) std::cout << " (" << group.size << " processes)";
    std::cout << " -> " << folder->target().string() << "\n";
    std::printf("case  robust  nominal  worst   feasible %% (5-50-95)      flexion (5-50-95)   load at nominal N (5-50-95)\n");
    for (const RobustnessCase& c : r.cases)
      std::printf("%4d  %6d  %7d  %5d%s  %6.1f %6.1f %6.1f   %5.0f %5.0f %5.0f   %7.1f %7.1f %7.1f\n", c.c.id, c.robust_count,
                  c.nominal.feasible_count, c.worst_case.feasible_count, c.worst_case_exact ? " " : "*", c.bands[0].p5,
                  c.bands[0].median, c.bands[0].p95, c.bands[1].p5, c.bands[1].median, c.bands[1].p95, c.bands[4].p5,
                  c.bands[4].median, c.bands[4].p95);
    std::printf(
        "(robust: postures held in >= %.0f %% of the samples; worst: every strength and moment-arm scale at its lower "
        "bound)\n",
        100.0 * r.probability);
    for (const RobustnessCase& c : r.cases)  // each case's own reason, where its corner is no bound
      if (!c.worst_case_exact) std::printf("(* case %d: not a bound: %s)\n", c.c.id, c.worst_case_inexact_reason.c_str());
  });
}

}  // namespace trunkfes::cli
