// `trunkfes export-controller`: one case's excitation maps as a posture controller's lookup table
// (JSON, a C header, the C99 runtime), with the table's interpolation error.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/controller_outputs.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {

void add_export_controller(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-controller",
      "One case's excitation over the posture grid as a controller's lookup table (JSON, C header, C99 runtime)");
  struct Options {
    std::string file, out = "controller";
    int case_id = 0, threads = 0;
    bool no_figures = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file, "Study file (TOML)")->required();
  cmd->add_option("--case", o->case_id, "The case whose excitations the table holds")->required();
  cmd->add_option("-o,--output", o->out, "Output folder (default: controller)");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--no-figures", o->no_figures, "Leave out the interpolation-error figure");
  cmd->callback([o] {
    const StudyDefinition study = read_study_file(o->file);
    check_case_option(o->case_id, study);  // before the model is loaded
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    ResultsFolder folder(o->out, {o->file, study.model_path});
    const auto t0 = std::chrono::steady_clock::now();
    const ControllerExport x =
        export_controller(model, plan_study(model, study, {o->case_id}), study.controller, o->case_id, o->threads);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ControllerProvenance p{o->file, read_text_file(o->file), study.model_path, read_text_file(study.model_path), !o->no_figures};
    write_controller_outputs(x, p, folder.staging());
    folder.commit();
    const ControllerTable& t = x.table;
    long in_region = 0;
    for (unsigned char r : t.region) in_region += r;
    std::cout << "export-controller " << study.name << ", case " << t.c.id << " (" << t.c.name << "): " << t.channels()
              << " channels x " << t.region.size() << " nodes, " << in_region << " in the region"
              << (t.mirror_roll ? ", roll mirrored" : ", not mirrored (" + t.mirror_reason + ")") << ", in " << seconds
              << " s -> " << folder.target().string() << "\n";
    const InterpolationError& e = x.error;
    std::printf("interpolation error at %ld cell centres (%ld not held exactly): max %.4f, RMS %.4f; moment left %.3g N m\n",
                e.cells_checked, e.cells_exact_infeasible, e.max, e.rms, e.max_moment_residual);
    std::printf("channel        max      RMS\n");
    for (std::size_t ch = 0; ch < t.channels(); ++ch)
      std::printf("%-12s %6.4f   %6.4f\n", t.c.channels[ch].name.c_str(), e.channel_max[ch], e.channel_rms[ch]);
  });
}

}  // namespace trunkfes::cli
