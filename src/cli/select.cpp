// `trunkfes select`: the best channel set by exhaustive search, into a results folder.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>

#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/report/select_outputs.hpp>
#include "cli/commands.hpp"
#include "cli/processes.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {

namespace {
struct SelectOptions {
  std::string file, out = "select";
  int threads = 0;
  bool force = false, quiet = false;
};

// The search's size, said before it starts (rank 0); refused when it cannot fit, unless --force.
void check_select_size(const Model& model, const StudyPlan& plan, const StudyDefinition& study, const SelectOptions& o,
                       const std::filesystem::path& target) {
  const SelectSize z = select_size(model, plan, study.select);
  RunSize size;
  size.what = "select " + study.name + ": " + std::to_string(z.sets) + " sets x " + std::to_string(z.postures) + " postures";
  size.threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  size.seconds = estimated_select_seconds(model, plan, study.select, z, o.threads);
  size.memory_bytes = resident_memory_bytes() + z.memory_bytes;
  size.disk_bytes = z.disk_bytes;
  size.smaller = "narrow the candidates or channels_per_side, or coarsen the grid";
  check_run_size(size, target, o.force);
}

// The proof's counts and the ranking: the top 10 and every study case, with the cases outside the
// search at the rank each would take.
void print_ranking(const SelectResult& r) {
  const SelectProof& p = r.proof;
  std::printf(
      "every set evaluated: %ld verdicts, %ld solved, %ld by a feasible subset, %ld by an infeasible relaxation "
      "(%ld QPs, %.1f %% of one per verdict)\n",
      p.verdicts, p.solved, p.by_subset, p.by_relaxation, p.own_qps + p.relaxation_qps,
      100.0 * static_cast<double>(p.own_qps + p.relaxation_qps) / static_cast<double>(std::max(1L, p.verdicts)));
  const bool robust = r.robust_samples > 0;
  if (robust)
    std::printf("robust score: held in >= %.0f %% of %ld samples of [robustness], each searched as the nominal model (%ld QPs)\n",
                100.0 * r.robust_probability, r.robust_samples, r.robust_qps);
  std::cout << "rank  feasible %" << (robust ? "  robust %" : "")
            << "  flexion  extension  lateral  load at nominal (N)  case  channels   ((N): the rank a case "
               "outside the search would take)\n";
  auto robust_cell = [&](const ChannelSet& s) {
    char cell[16];
    std::snprintf(cell, sizeof cell, "  %8.1f", s.robust_percent_of_case1);
    return robust ? std::string(cell) : std::string();
  };
  auto range = [](double deg) { return std::isnan(deg) ? std::string("-") : std::to_string(static_cast<int>(std::lround(deg))); };
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    const ChannelSet& s = r.ranking[i];
    if (static_cast<int>(i) >= 10 && s.reference_case == 0) continue;  // the top 10 and every study case
    std::printf("%4zu  %10.1f%s  %7s  %9s  %7s  %19.1f  %4s  %s\n", i + 1, s.feasible_percent_of_case1, robust_cell(s).c_str(),
                range(s.extent.max_flexion_deg).c_str(), range(s.extent.max_extension_deg).c_str(),
                range(s.extent.max_lateral_bend_deg).c_str(), s.load_at_nominal,
                s.reference_case ? std::to_string(s.reference_case).c_str() : "", s.label.c_str());
  }
  for (const auto& o : r.outside_cases)  // not in the search: (the rank each would take)
    std::printf("%4s  %10.1f%s  %7s  %9s  %7s  %19.1f  %4d  %s (not in this search)\n",
                ("(" + std::to_string(o.rank_if_admitted) + ")").c_str(), o.scores.feasible_percent_of_case1,
                robust_cell(o.scores).c_str(), range(o.scores.extent.max_flexion_deg).c_str(),
                range(o.scores.extent.max_extension_deg).c_str(), range(o.scores.extent.max_lateral_bend_deg).c_str(),
                o.scores.load_at_nominal, o.id, o.scores.label.c_str());
}

void run_select_command(const SelectOptions& o) {
  const Stopwatch clock;
  const StudyDefinition study = read_study_file(o.file);
  if (!study.select.present) throw InputError(o.file + ": no [select] section: nothing to search");
  const Model model = load_study_model(study);
  print_model_warnings(model.warnings);
  // Under mpirun every process walks its share of the postures; rank 0 alone writes.
  const ProcessGroup& group = processes();
  std::optional<ResultsFolder> folder;
  open_results_folder_on_rank0(folder, o.out, {o.file, study.model_path});
  const std::string text = read_text_file(o.file);
  const StudyPlan plan = plan_study(model, study, {});  // every case: the search places them all
  on_rank0([&] { check_select_size(model, plan, study, o, folder->target()); }, "start the search");
  const auto progress = progress_reporter("select " + study.name, "postures", o.quiet || group.rank != 0);
  const SelectResult r =
      run_share([&] { return run_select(model, plan, study.select, study.robustness, o.threads, posture_share(), progress); });
  if (group.rank != 0) return;
  write_select_outputs(r, model, folder->staging(), text);
  folder->commit();
  std::cout << "select " << study.name << ": " << r.proof.sets << " sets of " << r.candidates.size() << " candidates x "
            << r.proof.postures << " postures in " << clock.text();
  if (group.size > 1) std::cout << " (" << group.size << " processes)";
  std::cout << " -> " << folder->target().string() << "\n";
  print_ranking(r);
}
}  // namespace

void add_select(CLI::App& app) {
  auto* cmd = app.add_subcommand("select", "Find the best channel set: every admissible set of [select]'s candidates, exactly");
  auto o = std::make_shared<SelectOptions>();
  add_study_argument(cmd, o->file, "Study file (TOML) with a [select] section");
  cmd->add_option("-o,--output", o->out, "Results folder (default: select)");
  cmd->add_flag("--force", o->force, "Run even when the estimate says the search needs more memory or disk than is free");
  cmd->add_flag("--quiet", o->quiet, "No progress reports while it runs");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->callback([o] {
    resolve_study_argument(o->file);
    run_select_command(*o);
  });
}

}  // namespace trunkfes::cli
