// `trunkfes simulate`: the seated user under one case's posture controller (the exported table
// plus the study file's PD feedback) through a scenario of desired postures and disturbances.
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/simulation_outputs.hpp>
#include <trunkfes/setup/scenario_file.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {

namespace {
struct SimulateOptions {
  std::string file, scenario, out = "simulation";
  int case_id = 0, threads = 0;
  bool no_figures = false, force = false, quiet = false;
};

// The run's size, said before it starts: the case's table (as export-controller) and the
// scenario's controller periods, each timed; refused when it cannot fit, unless --force.
void check_simulation_size(const Model& model, const StudyPlan& plan, const StudyDefinition& study, const Scenario& scenario,
                           const DynamicsSettings& dynamics, const SimulateOptions& o, const std::filesystem::path& target) {
  const ControllerSize table = controller_size(model, plan, o.case_id);
  const Case& c = find_case_result(plan.header, o.case_id).c;
  const SimulationSize z = simulation_size(model, c, scenario, study.simulation.closed_loop);
  const PostureTiming t = measure_posture_timing(model, plan_subset(plan, {o.case_id}));
  RunSize size;
  size.what = "simulate " + study.name + ": case " + std::to_string(o.case_id) + "'s table of " + std::to_string(table.nodes) +
              " nodes, then " + std::to_string(z.periods) + " controller periods";
  size.threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  size.seconds =
      static_cast<double>(table.nodes + table.cells) * (t.evaluate_seconds + 2 * t.qp_seconds) / size.threads +
      static_cast<double>(z.periods) * measure_seconds_per_period(model, plan.setup, c, study.simulation.closed_loop, dynamics);
  size.memory_bytes = resident_memory_bytes() + table.memory_bytes + z.memory_bytes;
  size.disk_bytes = z.disk_bytes;
  size.smaller = "shorten the scenario, lengthen controller_period_s, or coarsen the grid";
  check_run_size(size, target, o.force);
}
}  // namespace

void add_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate", "One case's posture controller (its table and PD feedback) on the seated user through a scenario");
  auto o = std::make_shared<SimulateOptions>();
  add_study_argument(cmd, o->file, "Study file (TOML; its [simulation] gives the controller's gains)");
  cmd->add_option("--case", o->case_id, "The case whose channels and table control the trunk")->required();
  cmd->add_option("--scenario", o->scenario, "Scenario file (TOML): desired postures and disturbances")->required();
  cmd->add_option("-o,--output", o->out, "Output folder (default: simulation)");
  cmd->add_option("--threads", o->threads,
                  "Threads for the table's grid, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--no-figures", o->no_figures, "Leave out the tracking-error and posture figures");
  cmd->add_flag("--force", o->force, "Run even when the estimate says the run needs more memory or disk than is free");
  cmd->add_flag("--quiet", o->quiet, "No progress reports while it runs");
  cmd->callback([o] {
    resolve_study_argument(o->file);
    const Stopwatch clock;
    const StudyDefinition study = read_study_file(o->file);
    check_case_option(o->case_id, study);  // before the model is loaded
    const Scenario scenario = read_scenario_file(o->scenario);
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    ResultsFolder folder(o->out, {o->file, study.model_path, o->scenario});
    const StudyPlan plan = plan_study(model, study, {o->case_id});
    const SeatedSetup& setup = plan.setup;
    const DynamicsSettings dynamics = dynamics_settings(study.simulation);
    check_simulation_size(model, plan, study, scenario, dynamics, *o, folder.target());
    const ControllerExport x =
        export_controller(model, plan, study.controller, o->case_id, o->threads,
                          progress_reporter("simulate " + study.name + " (table)", "posture solves", o->quiet));
    const SimulationResult r = simulate_closed_loop(model, setup, x.table, scenario, study.simulation.closed_loop, dynamics,
                                                    progress_reporter("simulate " + study.name, "periods", o->quiet));
    const SimulationProvenance p{o->file,     read_text_file(o->file),     study.model_path, read_text_file(study.model_path),
                                 o->scenario, read_text_file(o->scenario), !o->no_figures};
    write_simulation_outputs({model, x.table, scenario, study.simulation, r}, p, folder.staging());
    folder.commit();
    const double d = kDegPerRad;
    std::cout << "simulate " << study.name << ", case " << x.table.c.id << " (" << x.table.c.name << "), scenario '"
              << scenario.name << "': " << (r.fell ? "FELL" : "held");
    if (r.fell) std::cout << " at " << r.fell_at << " s";
    if (r.frames_outside_region > 0)
      std::cout << "; the desired posture was outside the table's region in " << r.frames_outside_region << " of "
                << r.frames.size() << " frames (from " << r.first_outside_region_at
                << " s): the nearest region node's excitations were used there";
    std::cout << "\n";
    std::printf("tracking error: pitch max %.2f deg, RMS %.2f deg; roll max %.2f deg, RMS %.2f deg; %zu frames in %s -> %s\n",
                r.max_pitch_error * d, r.rms_pitch_error * d, r.max_roll_error * d, r.rms_roll_error * d, r.frames.size(),
                clock.text().c_str(), folder.target().string().c_str());
  });
}

}  // namespace trunkfes::cli
