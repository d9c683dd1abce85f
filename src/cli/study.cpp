// `trunkfes study`: every case over the posture grid, into a results folder.
#include <omp.h>
#include <unistd.h>
#include <array>
#include <cmath>

#include <algorithm>
#include <chrono>
#include <exception>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/report/study_outputs.hpp>
#include <trunkfes/setup/study_run.hpp>
#include "cli/commands.hpp"
#include "cli/processes.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {

std::vector<int> parse_cases(const std::string& list, const std::string& flag, const StudyDefinition& study) {
  try {
    return parse_case_list(list, study);
  } catch (const InputError& e) {
    throw UsageError(flag + " '" + list + "': " + e.what());
  }
}

void check_case_option(int case_id, const StudyDefinition& study) {
  try {
    find_case(study, case_id);
  } catch (const InputError& e) {
    throw UsageError("--case " + std::to_string(case_id) + ": " + e.what());
  }
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {
// The size of a study, said before it starts; one that needs more memory or disk than
// is free is refused unless --force.
void check_study_size(const Model& model, const StudyPlan& plan, int threads, const std::vector<int>& maps,
                      const std::filesystem::path& target, bool force) {
  const StudyResult& h = plan.header;
  const double postures = static_cast<double>(h.pitch_deg.size() * h.roll_deg.size());
  const int used_threads = threads > 0 ? threads : omp_get_max_threads();
  const double seconds = measure_seconds_per_posture(model, plan) * postures / used_threads;
  const StudyOutputEstimate outputs = estimate_study_outputs(h, maps);
  const double disk = outputs.disk_bytes;
  const double memory = resident_memory_bytes() + estimated_streaming_bytes(model, plan) + outputs.memory_bytes;
  RunSize size;
  size.what = "study " + h.study.name + ": " + counted(static_cast<long>(h.cases.size()), "case") + " x " +
              std::to_string(static_cast<long>(postures)) + " postures";
  size.seconds = seconds;
  size.threads = used_threads;
  size.memory_bytes = memory;
  size.disk_bytes = disk;
  size.smaller = "shrink the grid or the cases";
  check_run_size(size, target, force);
}

}  // namespace

namespace {
struct StudyOptions {
  std::string file, out = "results", cases, excitations;
  int threads = 0;
  bool force = false, select = false, robustness = false, quiet = false;
};

// The cases to run and those whose excitation maps are drawn, checked against the study file.
std::pair<std::vector<int>, std::vector<int>> checked_cases(const StudyOptions& o, const StudyDefinition& study) {
  if (o.select && !study.select.present) throw UsageError("--select: " + o.file + " has no [select] section");
  if (o.robustness && !study.robustness.present) throw UsageError("--robustness: " + o.file + " has no [robustness] section");
  const std::vector<int> cases = o.cases.empty() ? std::vector<int>{} : parse_cases(o.cases, "--cases", study);
  const std::vector<int> maps =
      o.excitations.empty() ? study.excitation_map_cases : parse_cases(o.excitations, "--excitation-maps", study);
  if (!o.excitations.empty() && !cases.empty())
    for (int id : maps)
      if (id != 1 && std::find(cases.begin(), cases.end(), id) == cases.end())
        throw UsageError("--excitation-maps: case " + std::to_string(id) + " is not run (add it to --cases)");
  return {cases, maps};
}

// The case table: a row per case; a range is measured from the nominal posture, "-" where the case
// does not hold it.
void print_case_table(const StudyResult& r, const StudyDefinition& study) {
  std::cout << "case  channels/side  feasible %  max flexion  max extension  max lateral  load at nominal (N)\n";
  auto range = [](double deg, int width) {
    std::array<char, 32> b{};
    if (std::isnan(deg))
      std::snprintf(b.data(), b.size(), "%*s", width, "-");
    else
      std::snprintf(b.data(), b.size(), "%*.0f", width, deg);
    return std::string(b.data());
  };
  bool unheld = false;
  for (const auto& c : r.cases) {
    std::printf("%4d  %13zu  %10.1f  %s  %s  %s  %19.1f\n", c.c.id, channels_per_side(c.c, study), c.feasible_percent_of_case1,
                range(c.max_flexion_deg, 11).c_str(), range(c.max_extension_deg, 13).c_str(),
                range(c.max_lateral_bend_deg, 11).c_str(), c.load_at_nominal);
    unheld |= !c.nominal_feasible;
  }
  if (unheld) std::cout << "(-: the case does not hold the nominal posture, from which the ranges are measured)\n";
}

void print_selection(const SelectResult& selection, double seconds, const std::filesystem::path& folder) {
  const SelectProof& p = selection.proof;
  const ChannelSet& best = selection.ranking.front();
  std::cout << "select: " << p.sets << " sets x " << p.postures << " postures in " << duration(seconds)
            << "; best: " << best.label << " (" << std::fixed << std::setprecision(1) << best.feasible_percent_of_case1
            << " % of case 1" << (best.reference_case ? ", case " + std::to_string(best.reference_case) : std::string())
            << ") -> " << (folder / "select").string() << "\n";
}

// Rank 0 sizes the run and opens its folder and writer; under mpirun the others learn whether it
// could.
struct StudyOutputs {
  std::optional<ResultsFolder> folder;  // filled, then swapped in whole
  std::optional<StudyWriter> writer;
};
void open_study_outputs(const StudyOptions& o, const Model& model, const StudyDefinition& study, const StudyPlan& plan,
                        const std::vector<int>& maps, StudyOutputs& out) {
  std::exception_ptr refused;
  if (processes().rank == 0) try {
      out.folder.emplace(o.out, std::vector<std::filesystem::path>{o.file, study.model_path});
      check_study_size(model, plan, o.threads, maps, out.folder->target(), o.force);
      if (!study.hand_force_cases.empty()) check_hand_force_postures(model, plan);
      // The report mirrors a one-sided grid only where the study's answers are found symmetric.
      MirrorSymmetry mirror;
      if (study.figures) mirror = check_mirror_symmetry(model, plan);
      out.writer.emplace(plan, model, out.folder->staging(), maps, std::move(mirror));
    } catch (...) {
      refused = std::current_exception();
    }
  if (!agree_with_rank0(!refused)) {
    if (refused) std::rethrow_exception(refused);
    throw InputError("process 0 could not start the study");  // told by rank 0
  }
}

void run_study_command(const StudyOptions& o) {
  const Stopwatch clock;
  const StudyDefinition study = read_study_file(o.file);
  const Model model = load_study_model(study);
  print_model_warnings(model.warnings);
  // Everything the command line says is checked before the work.
  const auto [cases, maps] = checked_cases(o, study);
  const std::string text = read_text_file(o.file);
  StudyRequest request;
  request.case_ids = cases;
  request.excitation_cases = maps;
  request.select = o.select;
  request.robustness = o.robustness;
  request.threads = o.threads;
  const StudyRunPlan plan = plan_study_run(model, study, request);
  // Under mpirun every process solves its share of each block; rank 0 alone sizes the run and
  // writes, and tells the others when it cannot.
  const ProcessGroup& group = processes();
  StudyOutputs out;
  open_study_outputs(o, model, study, plan.grid, maps, out);
  StudyRun run;
  try {
    PostureBlockSink sink;
    if (out.writer) sink = [&](long first, auto& block) { out.writer->append(first, block); };
    run = run_study_file(model, study, plan, request, sink, progress_reporter("study " + study.name, "posture solves", o.quiet),
                         {block_share(), posture_share(), sample_share(), group.rank == 0});
  } catch (const std::exception& e) {
    if (group.size > 1) {  // the others may be waiting for this process's solutions
      std::cerr << "trunkfes: error (process " << group.rank << " of " << group.size << "): " << e.what() << "\n";
      abort_group_on_error(1);
    }
    throw;
  }
  if (group.rank != 0) return;
  const StudyResult& r = run.result;
  out.writer->finish(
      r, text,
      {run.selection ? &*run.selection : nullptr, run.criteria ? &*run.criteria : nullptr,
       run.hand_force ? &*run.hand_force : nullptr, run.robustness ? &*run.robustness : nullptr, study.select.present});
  out.folder->commit();
  std::cout << "study " << study.name << ": " << counted(static_cast<long>(r.cases.size()), "case") << " x "
            << r.pitch_deg.size() * r.roll_deg.size() << " postures in " << clock.text();
  if (group.size > 1) std::cout << " (" << group.size << " processes)";
  std::cout << " -> " << out.folder->target().string() << "\n";
  print_case_table(r, study);
  if (!run.hand_force_not_run.empty()) {
    std::cerr << "trunkfes: warning: [outputs] hand_force lists case";
    for (std::size_t i = 0; i < run.hand_force_not_run.size(); ++i) std::cerr << (i ? ", " : " ") << run.hand_force_not_run[i];
    std::cerr << ", which this run leaves out (--cases): no hand-force polytopes for "
              << (run.hand_force_not_run.size() == 1 ? "it" : "them") << "\n";
  }
  if (run.selection) print_selection(*run.selection, run.extra_seconds, out.folder->target());
}
}  // namespace

void add_study(CLI::App& app) {
  auto* cmd = app.add_subcommand("study", "Run a study: every case over the posture grid; tables, summaries, .sto");
  auto o = std::make_shared<StudyOptions>();
  add_study_argument(cmd, o->file, "Study file (TOML)");
  cmd->add_option("-o,--output", o->out, "Results folder");
  cmd->add_option("--cases", o->cases, "Case ids to run, e.g. 1,8,12-16 (case 1 always runs: it is the reference set)");
  cmd->add_option("--excitation-maps", o->excitations,
                  "Cases whose channel excitation maps to draw (default: the study file's [outputs], else 8,12)");
  cmd->add_flag("--select", o->select,
                "Also search every channel set of the study's [select] (as trunkfes select) into select/, with a section of "
                "the report on it");
  cmd->add_flag("--robustness", o->robustness,
                "Also run the study's [robustness] Monte Carlo (as trunkfes robustness) into robustness/, with a section of "
                "the report on it");
  cmd->add_flag("--force", o->force, "Run even when the estimate says the study needs more memory or disk than is free");
  cmd->add_flag("--quiet", o->quiet, "No progress reports while it runs");
  cmd->add_option("--threads", o->threads, "Threads, 1-256; 0 (the default) uses every core; results do not depend on it")
      ->check(CLI::Range(0, 256));
  cmd->callback([o] {
    resolve_study_argument(o->file);
    run_study_command(*o);
  });
}

}  // namespace trunkfes::cli
