// `trunkfes select`: the best channel set by exhaustive search, into a results folder.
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

namespace trunkfes::cli {

namespace {
struct SelectOptions {
  std::string file, out = "select";
  int threads = 0;
};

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
  const StudyDefinition study = read_study_file(o.file);
  if (!study.select.present) throw InputError(o.file + ": no [select] section: nothing to search");
  const Model model = load_study_model(study);
  print_model_warnings(model.warnings);
  // Under mpirun every process walks its share of the postures; rank 0 alone writes.
  const ProcessGroup& group = processes();
  std::optional<ResultsFolder> folder;
  open_results_folder_on_rank0(folder, o.out, {o.file, study.model_path});
  const std::string text = read_text_file(o.file);
  const auto t0 = std::chrono::steady_clock::now();
  const StudyPlan plan = plan_study(model, study, {});  // every case: the search places them all
  const SelectResult r =
      run_share([&] { return run_select(model, plan, study.select, study.robustness, o.threads, posture_share()); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (group.rank != 0) return;
  write_select_outputs(r, model, folder->staging(), text);
  folder->commit();
  std::cout << "select " << study.name << ": " << r.proof.sets << " sets of " << r.candidates.size() << " candidates x "
            << r.proof.postures << " postures in " << seconds << " s";
  if (group.size > 1) std::cout << " (" << group.size << " processes)";
  std::cout << " -> " << folder->target().string() << "\n";
  print_ranking(r);
}
}  // namespace

void add_select(CLI::App& app) {
  auto* cmd = app.add_subcommand("select", "Find the best channel set: every admissible set of [select]'s candidates, exactly");
  auto o = std::make_shared<SelectOptions>();
  cmd->add_option("FILE", o->file, "Study file (TOML) with a [select] section")->required();
  cmd->add_option("-o,--output", o->out, "Results folder (default: select)");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->callback([o] { run_select_command(*o); });
}

}  // namespace trunkfes::cli
