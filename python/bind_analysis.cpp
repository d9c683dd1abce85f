// trunkfes.select and trunkfes.robustness: the channel-set search and the Monte Carlo over the
// person, as `trunkfes select` and `trunkfes robustness` run them, results as tables and grids.
#include <omp.h>

#include <limits>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/study/study.hpp>
#include "bindings.hpp"

using namespace pybind11::literals;

namespace trunkfes::python {
namespace {

// A study with a [section] the analysis needs, or InputError as the command line gives it.
void require_section(const PyStudy& s, bool present, const std::string& section, const std::string& what) {
  if (!present) throw InputError(s.study->file + ": no [" + section + "] section: nothing to " + what);
}

struct PySelectResult {
  std::shared_ptr<const SelectResult> result;

  // ranking.csv's columns, a row per admissible set, best first.
  PyTable ranking() const {
    const SelectResult& r = *result;
    PyTable t;
    std::vector<long> rank, per_side, feasible, reference;
    std::vector<std::string> label;
    std::vector<double> percent, flexion, extension, lateral, load, robust_percent;
    std::vector<long> robust_count;
    std::vector<bool> nominal, pareto(r.ranking.size(), false);
    for (int i : r.pareto_front) pareto[static_cast<std::size_t>(i)] = true;
    const std::size_t objectives = r.ranking.empty() ? 0 : r.ranking.front().objective.size();
    std::vector<std::vector<double>> objective(objectives);
    for (std::size_t i = 0; i < r.ranking.size(); ++i) {
      const ChannelSet& s = r.ranking[i];
      rank.push_back(static_cast<long>(i) + 1);
      label.push_back(s.label);
      per_side.push_back(s.channels_per_side);
      feasible.push_back(s.feasible_count);
      percent.push_back(s.feasible_percent_of_case1);
      nominal.push_back(s.extent.nominal_feasible);
      flexion.push_back(s.extent.max_flexion_deg);
      extension.push_back(s.extent.max_extension_deg);
      lateral.push_back(s.extent.max_lateral_bend_deg);
      load.push_back(s.load_at_nominal);
      for (std::size_t k = 0; k < objectives; ++k) objective[k].push_back(s.objective[k]);
      reference.push_back(s.reference_case);
      robust_count.push_back(s.robust_count);
      robust_percent.push_back(s.robust_percent_of_case1);
    }
    t.add_counts("rank", rank);
    t.add_text("channels", label);
    t.add_counts("channels_per_side", per_side);
    t.add_counts("feasible_postures", feasible);
    t.add_numbers("feasible_percent_of_case1", percent);
    t.add_flags("nominal_feasible", nominal);
    t.add_numbers("max_flexion_deg", flexion);
    t.add_numbers("max_extension_deg", extension);
    t.add_numbers("max_lateral_bend_deg", lateral);
    t.add_numbers("load_at_nominal_N", load);
    for (std::size_t k = 0; k < objectives; ++k)
      t.add_numbers(objectives == 1 ? "objective" : "objective_" + std::to_string(k + 1), objective[k]);
    t.add_counts("reference_case", reference);  // 0: no study case has exactly these channels
    t.add_flags("pareto", pareto);
    if (r.robust_samples > 0) {
      t.add_counts("robust_postures", robust_count);
      t.add_numbers("robust_feasible_percent_of_case1", robust_percent);
    }
    return t;
  }

  // Where the set of `rank` (1 = best) holds the posture, [pitch, roll].
  py::array_t<bool> holds(long rank) const {
    const SelectResult& r = *result;
    if (rank < 1 || rank > static_cast<long>(r.ranking.size()))
      throw InputError("holds: rank " + std::to_string(rank) + " is not 1 to " + std::to_string(r.ranking.size()));
    const ChannelSet& s = r.ranking[static_cast<std::size_t>(rank - 1)];
    const std::size_t np = r.header.pitch_deg.size(), nr = r.header.roll_deg.size();
    std::vector<unsigned char> held(np * nr);
    for (std::size_t g = 0; g < held.size(); ++g) held[g] = r.holds(s, g) ? 1 : 0;
    return as_bool_grid(held, np, nr);
  }

  py::dict proof() const {
    const SelectProof& p = result->proof;
    return py::dict("sets"_a = p.sets, "postures"_a = p.postures, "verdicts"_a = p.verdicts, "own_qps"_a = p.own_qps,
                    "relaxation_qps"_a = p.relaxation_qps, "solved"_a = p.solved, "by_subset"_a = p.by_subset,
                    "by_relaxation"_a = p.by_relaxation, "robust_samples"_a = result->robust_samples,
                    "robust_qps"_a = result->robust_qps);
  }

  // The study's cases outside the search, each with the rank it would take.
  PyTable outside_cases() const {
    PyTable t;
    std::vector<long> id, rank;
    std::vector<std::string> label;
    std::vector<double> percent, load;
    for (const SelectResult::OutsideCase& o : result->outside_cases) {
      id.push_back(o.id);
      rank.push_back(o.rank_if_admitted);
      label.push_back(o.scores.label);
      percent.push_back(o.scores.feasible_percent_of_case1);
      load.push_back(o.scores.load_at_nominal);
    }
    t.add_counts("case", id);
    t.add_text("channels", label);
    t.add_counts("rank_if_admitted", rank);
    t.add_numbers("feasible_percent_of_case1", percent);
    t.add_numbers("load_at_nominal_N", load);
    return t;
  }
};

PySelectResult select(const PyStudy& study, int threads, const std::optional<PyModel>& model, bool force,
                      const std::optional<py::function>& progress) {
  check_threads("select", threads);
  require_section(study, study.study->select.present, "select", "search");
  const PyModel m = model_of(study, model);
  const StudyPlan plan = plan_study(*m.model, *study.study, {});  // every case: the search places them all
  const SelectSize z = select_size(*m.model, plan, study.study->select);
  refuse_unless_it_fits("select: study " + study.study->name + " (" + std::to_string(z.sets) + " sets x " +
                            std::to_string(z.postures) + " postures)",
                        z.memory_bytes, force, "narrow the candidates or channels_per_side, or coarsen the grid");
  py::gil_scoped_release release;
  auto r = std::make_shared<const SelectResult>(
      run_select(*m.model, plan, study.study->select, study.study->robustness, threads, {}, progress_callback(progress)));
  return {r};
}

// One case of a robustness run: its tables and grids.
py::dict robustness_case(const RobustnessResult& r, const RobustnessCase& rc) {
  const std::size_t np = r.pitch_deg.size(), nr = r.roll_deg.size();
  PyTable summary;  // a row each: the nominal model, the worst case, the samples' 5th, 50th, 95th percentiles
  summary.add_text("of", {"nominal", "worst_case", "p5", "median", "p95"});
  for (int k = 0; k < 5; ++k)
    summary.add_numbers(kRobustnessSummaryNames[k], {summary_value(rc.nominal, k), summary_value(rc.worst_case, k),
                                                     rc.bands[k].p5, rc.bands[k].median, rc.bands[k].p95});
  PyTable samples;  // case_NN_samples.csv
  std::vector<long> index, count;
  for (std::size_t k = 0; k < rc.samples.size(); ++k) {
    index.push_back(static_cast<long>(k));
    count.push_back(rc.samples[k].feasible_count);
  }
  samples.add_counts("sample", index);
  samples.add_counts("feasible_count", count);
  for (int m = 0; m < 5; ++m) {
    std::vector<double> v;
    for (const RobustnessSummary& s : rc.samples) v.push_back(summary_value(s, m));
    samples.add_numbers(kRobustnessSummaryNames[m], v);
  }
  for (std::size_t d = 0; d < rc.draw_labels.size(); ++d) {
    std::vector<double> v;
    for (const auto& draw : rc.draws) v.push_back(draw[d]);
    samples.add_numbers(rc.draw_labels[d], v);
  }
  PyTable tornado;  // per parameter: each result with that parameter at its low and its high end
  tornado.add_text("parameter", r.parameter_names);
  for (int m = 0; m < 5; ++m) {
    std::vector<double> low, high;
    for (std::size_t p = 0; p < rc.low.size(); ++p) {
      low.push_back(summary_value(rc.low[p], m));
      high.push_back(summary_value(rc.high[p], m));
    }
    tornado.add_numbers(std::string(kRobustnessSummaryNames[m]) + ":low", low);
    tornado.add_numbers(std::string(kRobustnessSummaryNames[m]) + ":high", high);
  }
  std::vector<double> probability;
  for (int held : rc.held_count) probability.push_back(static_cast<double>(held) / static_cast<double>(r.samples));
  std::vector<unsigned char> nominal(rc.nominal_held.begin(), rc.nominal_held.end()),
      worst(rc.worst_held.begin(), rc.worst_held.end());
  return py::dict("id"_a = rc.c.id, "name"_a = rc.c.name, "channel_names"_a = names_of(rc.c.channels), "summary"_a = summary,
                  "samples"_a = samples, "tornado"_a = tornado, "probability_held"_a = as_grid(probability, np, nr),
                  "nominal_held"_a = as_bool_grid(nominal, np, nr), "worst_case_held"_a = as_bool_grid(worst, np, nr),
                  "robust_postures"_a = rc.robust_count, "worst_case_exact"_a = rc.worst_case_inexact_reason.empty(),
                  "worst_case_inexact_reason"_a = rc.worst_case_inexact_reason);
}

struct PyRobustnessResult {
  std::shared_ptr<const RobustnessResult> result;
  py::dict case_dict(int id) const {
    for (const RobustnessCase& rc : result->cases)
      if (rc.c.id == id) return robustness_case(*result, rc);
    throw InputError(result->study.file + ": case " + std::to_string(id) + " was not run");
  }
};

PyRobustnessResult robustness(const PyStudy& study, const std::optional<std::vector<int>>& cases, long samples, int threads,
                              const std::optional<PyModel>& model, bool force, const std::optional<py::function>& progress) {
  check_threads("robustness", threads);
  if (samples < 0) throw InputError("robustness: samples must be 0 (the study's) or more, not " + std::to_string(samples));
  require_section(study, study.study->robustness.present, "robustness", "sample");
  const StudyDefinition& def = *study.study;
  const std::vector<int> ids = cases.value_or(std::vector<int>{});
  for (int id : ids) find_case(def, id);  // an unknown case: InputError naming the study file
  const PyModel m = model_of(study, model);
  const StudyPlan plan = plan_study(*m.model, def, robustness_cases(def, def.robustness, ids));
  const RobustnessSize z = robustness_size(*m.model, plan, def.robustness, ids, samples);
  refuse_unless_it_fits("robustness: study " + def.name + " (" + std::to_string(z.cases) + " cases x " +
                            std::to_string(z.samples) + " samples x " + std::to_string(z.postures) + " postures)",
                        z.memory_bytes, force, "take fewer samples or cases, or coarsen the grid");
  py::gil_scoped_release release;
  auto r = std::make_shared<const RobustnessResult>(
      run_robustness(*m.model, plan, def.robustness, ids, threads, samples, {}, progress_callback(progress)));
  return {r};
}

}  // namespace

void bind_analysis(py::module_& m) {
  py::class_<PySelectResult>(m, "SelectResult", "Every admissible channel set of [select], ranked (trunkfes select).")
      .def_property_readonly(
          "pitch_deg", [](const PySelectResult& r) { return as_array(r.result->header.pitch_deg); },
          "The grid's trunk pitches (deg), the first index of holds().")
      .def_property_readonly(
          "roll_deg", [](const PySelectResult& r) { return as_array(r.result->header.roll_deg); },
          "The grid's trunk rolls (deg), the second index of holds().")
      .def_property_readonly(
          "candidates", [](const PySelectResult& r) { return r.result->candidates; },
          "The candidate channels, each as the segments it stimulates together.")
      .def_property_readonly("ranking", &PySelectResult::ranking,
                             "ranking.csv as a Table: a row per set, best first (rank 1); feasible % is of case 1's "
                             "feasible postures; pareto marks the Pareto front.")
      .def_property_readonly(
          "pareto_front",
          [](const PySelectResult& r) {
            std::vector<long> ranks;
            for (int i : r.result->pareto_front) ranks.push_back(i + 1);
            return ranks;
          },
          "The ranks of the sets on the Pareto front (feasible postures, load at nominal, flexion).")
      .def_property_readonly("outside_cases", &PySelectResult::outside_cases,
                             "The study's cases outside the search, each with the rank it would take.")
      .def_property_readonly("proof", &PySelectResult::proof,
                             "How the verdicts were reached: sets, postures, verdicts, QPs, and the verdicts proved by "
                             "subsets and relaxations.")
      .def("holds", &PySelectResult::holds, "rank"_a,
           "Where the set of that rank (1 = best) holds the posture: a bool array [pitch, roll].")
      .def(
          "to_pandas", [](const PySelectResult& r) { return py::cast(r.ranking()).attr("to_pandas")(); },
          "The ranking as a pandas.DataFrame.");
  m.def("select", &select, "study"_a, "threads"_a = 0, "model"_a = py::none(), "force"_a = false, "progress"_a = py::none(),
        "Finds the best channel set: every admissible set of the study's [select] candidates over its grid, exactly, "
        "as trunkfes select. threads 0 (every core) to 256; a search estimated to need more memory than is available "
        "raises InputError unless force=True; progress(done, total) is called as postures finish. The GIL is released "
        "while it runs.");

  py::class_<PyRobustnessResult>(m, "RobustnessResult",
                                 "The study's cases over [robustness]'s samples of the person (trunkfes robustness).")
      .def_property_readonly(
          "pitch_deg", [](const PyRobustnessResult& r) { return as_array(r.result->pitch_deg); },
          "The grid's trunk pitches (deg), the first index of the grids.")
      .def_property_readonly(
          "roll_deg", [](const PyRobustnessResult& r) { return as_array(r.result->roll_deg); },
          "The grid's trunk rolls (deg), the second index of the grids.")
      .def_property_readonly(
          "samples", [](const PyRobustnessResult& r) { return r.result->samples; }, "The number of samples drawn.")
      .def_property_readonly(
          "seed", [](const PyRobustnessResult& r) { return r.result->seed; }, "The random seed ([robustness] seed).")
      .def_property_readonly(
          "probability", [](const PyRobustnessResult& r) { return r.result->probability; },
          "The share of samples a posture must be held in to be held robustly.")
      .def_property_readonly(
          "parameter_names", [](const PyRobustnessResult& r) { return r.result->parameter_names; },
          "The uncertain parameters, the rows of each case's tornado.")
      .def_property_readonly(
          "case_ids",
          [](const PyRobustnessResult& r) {
            std::vector<int> ids;
            for (const RobustnessCase& c : r.result->cases) ids.push_back(c.c.id);
            return ids;
          },
          "The ids of the cases run.")
      .def("case", &PyRobustnessResult::case_dict, "id"_a,
           "One case: summary (Table: nominal, worst case and the samples' 5th/50th/95th percentiles; feasible_percent_of_grid "
           "is of the grid's postures), samples (Table: a row per sample with its draws), tornado (Table), "
           "probability_held, nominal_held, worst_case_held ([pitch, roll]), robust_postures, worst_case_exact and "
           "worst_case_inexact_reason.");
  m.def("robustness", &robustness, "study"_a, "cases"_a = py::none(), "samples"_a = 0, "threads"_a = 0, "model"_a = py::none(),
        "force"_a = false, "progress"_a = py::none(),
        "Runs the study's cases over [robustness]'s samples (samples 0: the study's number), as trunkfes robustness; "
        "cases None: [robustness] cases. threads 0 (every core) to 256; a run estimated to need more memory than is "
        "available raises InputError unless force=True; progress(done, total) is called as samples finish. The GIL "
        "is released while it runs.");
}

}  // namespace trunkfes::python
