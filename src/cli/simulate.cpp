// `trunkfes simulate`: the seated user under one case's posture controller (the exported table
// plus the study file's PD feedback) through a scenario of desired postures and disturbances.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/simulation_outputs.hpp>
#include <trunkfes/setup/scenario_file.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {

void add_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate", "One case's posture controller (its table and PD feedback) on the seated user through a scenario");
  struct Options {
    std::string file, scenario, out = "simulation";
    int case_id = 0, threads = 0;
    bool no_figures = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file, "Study file (TOML; its [simulation] gives the controller's gains)")->required();
  cmd->add_option("--case", o->case_id, "The case whose channels and table control the trunk")->required();
  cmd->add_option("--scenario", o->scenario, "Scenario file (TOML): desired postures and disturbances")->required();
  cmd->add_option("-o,--output", o->out, "Output folder (default: simulation)");
  cmd->add_option("--threads", o->threads,
                  "Threads for the table's grid, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--no-figures", o->no_figures, "Leave out the tracking-error and posture figures");
  cmd->callback([o] {
    const StudyDefinition study = read_study_file(o->file);
    check_case_option(o->case_id, study);  // before the model is loaded
    const Scenario scenario = read_scenario_file(o->scenario);
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    ResultsFolder folder(o->out, {o->file, study.model_path, o->scenario});
    const auto t0 = std::chrono::steady_clock::now();
    const StudyPlan plan = plan_study(model, study, {o->case_id});
    const ControllerExport x = export_controller(model, plan, study.controller, o->case_id, o->threads);
    const SeatedSetup& setup = plan.setup;
    DynamicsSettings dynamics;
    dynamics.dof_damping = study.simulation.dof_damping;
    dynamics.activation_time = study.simulation.activation_time;
    dynamics.deactivation_time = study.simulation.deactivation_time;
    dynamics.coupled_levels = study.simulation.rigid_coupled_levels ? CoupledLevels::Rigid : CoupledLevels::Tissue;
    const SimulationResult r = simulate_closed_loop(model, setup, x.table, scenario, study.simulation.closed_loop, dynamics);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SimulationProvenance p{o->file,     read_text_file(o->file),     study.model_path, read_text_file(study.model_path),
                                 o->scenario, read_text_file(o->scenario), !o->no_figures};
    write_simulation_outputs({model, x.table, scenario, study.simulation, r}, p, folder.staging());
    folder.commit();
    const double d = kDegPerRad;
    std::cout << "simulate " << study.name << ", case " << x.table.c.id << " (" << x.table.c.name << "), scenario '"
              << scenario.name << "': " << (r.fell ? "FELL" : "held");
    if (r.fell) std::cout << " at " << r.fell_at << " s";
    std::cout << "\n";
    std::printf("tracking error: pitch max %.2f deg, RMS %.2f deg; roll max %.2f deg, RMS %.2f deg; %zu frames in %.2f s -> %s\n",
                r.max_pitch_error * d, r.rms_pitch_error * d, r.max_roll_error * d, r.rms_roll_error * d, r.frames.size(),
                seconds, folder.target().string().c_str());
  });
}

}  // namespace trunkfes::cli
