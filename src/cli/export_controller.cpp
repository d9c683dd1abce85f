// `trunkfes export-controller`: one case's excitation maps as a posture controller's lookup table
// (JSON, a C header, the C99 runtime), with the table's interpolation error.
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/controller_outputs.hpp>
#include "cli/commands.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {

namespace {
// The export's size, said before it starts: the grid solved whole (evaluation and two QPs a node,
// case 1's and the case's), then every cell centre; refused when it cannot fit, unless --force.
void check_controller_size(const Model& model, const StudyPlan& plan, const StudyDefinition& study, int case_id, int threads,
                           const std::filesystem::path& target, bool force) {
  const ControllerSize z = controller_size(model, plan, case_id);
  const PostureTiming t = measure_posture_timing(model, plan_subset(plan, {case_id}));
  RunSize size;
  size.what = "export-controller " + study.name + ": case " + std::to_string(case_id) + ", " + std::to_string(z.channels) +
              " channels x " + std::to_string(z.nodes) + " nodes and " + std::to_string(z.cells) + " cells";
  size.threads = threads > 0 ? threads : omp_get_max_threads();
  size.seconds = static_cast<double>(z.nodes + z.cells) * (t.evaluate_seconds + 2 * t.qp_seconds) / size.threads;
  size.memory_bytes = resident_memory_bytes() + z.memory_bytes;
  size.disk_bytes = z.disk_bytes;
  size.smaller = "coarsen the grid";
  check_run_size(size, target, force);
}
}  // namespace

void add_export_controller(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-controller",
      "One case's excitation over the posture grid as a controller's lookup table (JSON, C header, C99 runtime)");
  struct Options {
    std::string file, out = "controller";
    int case_id = 0, threads = 0;
    bool no_figures = false, force = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  add_study_argument(cmd, o->file, "Study file (TOML)");
  cmd->add_option("--case", o->case_id, "The case whose excitations the table holds")->required();
  cmd->add_option("-o,--output", o->out, "Output folder (default: controller)");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--no-figures", o->no_figures, "Leave out the interpolation-error figure");
  cmd->add_flag("--force", o->force, "Run even when the estimate says the export needs more memory or disk than is free");
  cmd->add_flag("--quiet", o->quiet, "No progress reports while it runs");
  cmd->callback([o] {
    resolve_study_argument(o->file);
    const Stopwatch clock;
    const StudyDefinition study = read_study_file(o->file);
    check_case_option(o->case_id, study);  // before the model is loaded
    const Model model = load_study_model(study);
    print_model_warnings(model.warnings);
    ResultsFolder folder(o->out, {o->file, study.model_path});
    const StudyPlan plan = plan_study(model, study, {o->case_id});
    check_controller_size(model, plan, study, o->case_id, o->threads, folder.target(), o->force);
    const ControllerExport x =
        export_controller(model, plan, study.controller, o->case_id, o->threads,
                          progress_reporter("export-controller " + study.name, "posture solves", o->quiet));
    ControllerProvenance p{o->file, read_text_file(o->file), study.model_path, read_text_file(study.model_path), !o->no_figures};
    write_controller_outputs(x, p, folder.staging());
    folder.commit();
    const ControllerTable& t = x.table;
    long in_region = 0;
    for (unsigned char r : t.region) in_region += r;
    std::cout << "export-controller " << study.name << ", case " << t.c.id << " (" << t.c.name << "): " << t.channels()
              << " channels x " << t.region.size() << " nodes, " << in_region << " in the region"
              << (t.mirror_roll ? ", roll mirrored" : ", not mirrored (" + t.mirror_reason + ")") << ", in " << clock.text()
              << " -> " << folder.target().string() << "\n";
    const InterpolationError& e = x.error;
    std::printf("interpolation error at %ld cell centres (%ld not held exactly): max %.4f, RMS %.4f; moment left %.3g N m\n",
                e.cells_checked, e.cells_exact_infeasible, e.max, e.rms, e.max_moment_residual);
    std::printf("channel        max      RMS\n");
    for (std::size_t ch = 0; ch < t.channels(); ++ch)
      std::printf("%-12s %6.4f   %6.4f\n", t.c.channels[ch].name.c_str(), e.channel_max[ch], e.channel_rms[ch]);
  });
}

}  // namespace trunkfes::cli
