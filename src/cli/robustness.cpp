// `trunkfes robustness`: the study's cases under uncertain parameters (Monte Carlo), into a results folder.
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

namespace trunkfes::cli {

void add_robustness(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "robustness", "How sure the answer is: the study's cases under [robustness]'s uncertain parameters (Monte Carlo)");
  struct Options {
    std::string file, out = "robustness", cases;
    long samples = 0;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file, "Study file (TOML) with a [robustness] section")->required();
  cmd->add_option("-o,--output", o->out, "Results folder (default: robustness)");
  cmd->add_option("--samples", o->samples, "Samples (default: the study file's)")->check(CLI::Range(1L, 10000000L));
  cmd->add_option("--cases", o->cases, "Case ids, e.g. 8,12 (default: [robustness] cases, else the excitation-map cases)");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->callback([o] {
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
    const auto t0 = std::chrono::steady_clock::now();
    const StudyPlan plan = plan_study(model, study, robustness_cases(study, study.robustness, cases));
    const RobustnessResult r =
        run_share([&] { return run_robustness(model, plan, study.robustness, cases, o->threads, o->samples, sample_share()); });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (group.rank != 0) return;
    write_robustness_outputs(r, folder->staging(), text);
    folder->commit();
    std::cout << "robustness " << study.name << ": " << r.cases.size() << " cases x " << r.samples << " samples x "
              << r.pitch_deg.size() * r.roll_deg.size() << " postures in " << seconds << " s";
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
        "bound%s)\n",
        100.0 * r.probability, "; * not a bound: a channel's muscles are drawn apart");
  });
}

}  // namespace trunkfes::cli
