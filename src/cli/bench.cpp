// `trunkfes bench`: speed figures (Google Benchmark), never asserted in tests.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include <unistd.h>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>

#include <trunkfes/analysis/hand_force.hpp>
#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/controller/controller.hpp>
#include <trunkfes/dynamics/closed_loop.hpp>
#include <trunkfes/dynamics/seated_dynamics.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/optimization/ipopt_reference.hpp>
#include <trunkfes/posture/posture.hpp>
#include <trunkfes/statics/passive_moments.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/study.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {

// Wall time of `run` (s), the median of 3 runs.
template <class Run>
double median_of_3_seconds(const Run& run) {
  std::vector<double> seconds;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds[1];
}

// Poses drawn uniformly inside each free coordinate's range (seeded: repeatable).
// Times one full seated posture evaluation (posture to coordinates, kinematics, every length,
// joint-level moment arms, gravity, passive moments), walking the reference grid (81 x 21).
void register_posture_evaluation(const std::string& name, const std::shared_ptr<const Model>& model,
                                 const std::shared_ptr<const SeatedSetup>& setup, double min_time, int repetitions) {
  benchmark::RegisterBenchmark(name.c_str(),
                               [model, setup](benchmark::State& st) {
                                 SeatedWorkspace ws(*model);
                                 PostureSolution sol;
                                 int i = 0;
                                 for (auto _ : st) {
                                   const double pitch = (-25.0 + (i % 81)) * kDeg, roll = ((i / 81) % 21) * kDeg;
                                   ++i;
                                   evaluate_seated_posture(*model, *setup, pitch, roll, ws, sol);
                                   benchmark::DoNotOptimize(sol.required_moment.data());
                                   benchmark::DoNotOptimize(ws.pose.geometry.moment_arm.data());
                                 }
                               })
      ->Unit(benchmark::kMicrosecond)
      ->MinTime(min_time)
      ->Repetitions(repetitions)
      ->ReportAggregatesOnly(true);
}

std::vector<std::vector<double>> random_poses(const Model& m, int n) {
  std::mt19937_64 rng(12345);
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    std::vector<double> q = m.default_coordinates();
    for (int c : m.free_coordinates()) {
      const Coordinate& co = m.coordinates[c];
      const double lo = std::max(co.range_min, -std::numbers::pi), hi = std::min(co.range_max, std::numbers::pi);
      q[c] = lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    }
    apply_couplers(m, q);
    out.push_back(q);
  }
  return out;
}

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  MedianReporter() : ConsoleReporter(isatty(1) ? OO_ColorTabular : OO_Tabular) {}
  std::map<std::string, double> median_us;
  // The machine, without the library's "built as DEBUG" warning: Debian builds Google Benchmark
  // without NDEBUG, which concerns its own loop, not the code it times (built with -O2).
  bool ReportContext(const Context& context) override {
    name_field_width_ = context.name_field_width;
    printed_header_ = false;
    prev_counters_.clear();
    const benchmark::CPUInfo& cpu = context.cpu_info;
    std::cout << "Run on " << cpu.num_cpus << " CPUs at " << std::fixed << std::setprecision(0) << cpu.cycles_per_second / 1e6
              << " MHz; load average";
    for (double l : cpu.load_avg) std::cout << " " << std::setprecision(2) << l;
    std::cout << "\n";
    return true;
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      // With one repetition Google Benchmark reports the run itself and no aggregates.
      if ((r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") ||
          (r.run_type == Run::RT_Iteration && r.repetitions <= 1))
        median_us[r.run_name.function_name] = r.GetAdjustedRealTime();  // in the run's unit: us
  }
};

std::filesystem::path default_reference_dir() {
  if (const char* env = std::getenv("TRUNKFES_REFERENCE_MODELS")) return env;
  return std::filesystem::path("..") / "shared" / "reference" / "models";  // run from the repository
}

struct BenchOptions {
  std::vector<std::string> models;
  double min_time = 0.2;
  int repetitions = 5;
  bool skip_select = false;
};

struct BenchModel {
  std::string label, file;
  double target_us;
};

// A static-optimization QP of the seated model, kept to time the solver alone.
struct Qp {
  Eigen::VectorXd D, b;
  Eigen::MatrixXd A;
  Eigen::VectorXd load_moment;  // the hand load's, per newton (for the maximum-load LP)
  bool feasible = false;        // the QP holds the posture (the study solves the LP only then)
};

// The 318-fascicle lumbar model's study, when ../shared has the model.
struct Large {
  StudyDefinition study;
  std::shared_ptr<Model> model;
  std::shared_ptr<SeatedSetup> setup;
  std::vector<Case> cases;
};

constexpr double kSeatedTargetUs = 20.0;

// One full pose evaluation of each reference model present (and of each --model file).
std::vector<BenchModel> register_pose_evaluations(const BenchOptions& opt, std::vector<std::unique_ptr<Model>>& models) {
  std::vector<BenchModel> cases;
  const auto ref = default_reference_dir();
  if (std::filesystem::exists(ref / "gait2392_thelen2003muscle.osim")) {
    cases.push_back({"gait2392 (92 muscles)", (ref / "gait2392_thelen2003muscle.osim").string(), 50.0});
    cases.push_back({"Pose2Sim lumbar (318 fascicles)", (ref / "Model_Pose2Sim_muscles_flex.osim").string(), 1000.0});
    cases.push_back({"Rajagopal2016 (80 muscles, 40 wraps)", (ref / "Rajagopal2016.osim").string(), 0.0});
  } else {
    std::cout << "reference models not found in " << ref.string()
              << " (set TRUNKFES_REFERENCE_MODELS); timing only --model files\n";
  }
  for (const auto& f : opt.models) cases.push_back({f, f, 0.0});
  for (const BenchModel& c : cases) {
    models.push_back(std::make_unique<Model>(read_osim_file(c.file)));
    const Model* m = models.back().get();
    auto poses = std::make_shared<std::vector<std::vector<double>>>(random_poses(*m, 64));
    benchmark::RegisterBenchmark(("pose_evaluation/" + c.label).c_str(),
                                 [m, poses](benchmark::State& st) {
                                   PoseWorkspace ws = make_pose_workspace(*m);
                                   std::size_t i = 0;
                                   for (auto _ : st) {
                                     ws.kin.q = (*poses)[i++ % poses->size()];
                                     evaluate_pose(*m, ws);
                                     benchmark::DoNotOptimize(ws.moment_arm_generalized.data());
                                     benchmark::DoNotOptimize(ws.gravity_generalized.data());
                                   }
                                 })
        ->Unit(benchmark::kMicrosecond)
        ->MinTime(opt.min_time)
        ->Repetitions(opt.repetitions)
        ->ReportAggregatesOnly(true);
  }
  return cases;
}

// The seated model's posture evaluation, and its QPs (reference cases 1 and 8) timed alone.
std::shared_ptr<std::vector<Qp>> register_seated(const BenchOptions& opt, const std::shared_ptr<Model>& seated,
                                                 const StudyDefinition& reference,
                                                 const std::shared_ptr<SeatedSetup>& seated_setup) {
  register_posture_evaluation("posture_evaluation/seated trunk-hip model", seated, seated_setup, opt.min_time, opt.repetitions);
  // The static-optimization QP alone, on the seated model's postures (reference study, cases 1 and 8).
  auto qps = std::make_shared<std::vector<Qp>>();
  {
    const StudyDefinition& study = reference;
    const Model& m = *seated;
    const SeatedSetup& setup = *seated_setup;
    SeatedWorkspace sw(m);
    for (int id : {1, 8}) {
      const Case c = build_case(m, study, study.cases[static_cast<std::size_t>(id - 1)]);
      for (double pitch = -25; pitch <= 55; pitch += 5)
        for (double roll = 0; roll <= 20; roll += 5) {
          PostureSolution sol;
          evaluate_seated_posture(m, setup, pitch * kDeg, roll * kDeg, sw, sol);
          ChannelQp cq;
          build_channel_qp(c, sw.capacity, cq);
          Qp q{cq.D, sol.required_moment, cq.A, seated_hand_load_moment(m, setup, sw.pose.kin), false};
          q.feasible = solve_qp(q.D, q.A, q.b, sw.qp).status == QpStatus::Optimal;
          qps->push_back(q);
        }
    }
  }
  benchmark::RegisterBenchmark("qp_solve/seated postures (cases 1 and 8)",
                               [qps](benchmark::State& st) {
                                 QpWorkspace ws;
                                 std::size_t i = 0;
                                 for (auto _ : st) {
                                   const Qp& q = (*qps)[i++ % qps->size()];
                                   benchmark::DoNotOptimize(solve_qp(q.D, q.A, q.b, ws).objective);
                                 }
                               })
      ->Unit(benchmark::kMicrosecond)
      ->MinTime(opt.min_time)
      ->Repetitions(opt.repetitions)
      ->ReportAggregatesOnly(true);
  // The maximum-load LP alone on the postures the QP holds: max L, A u + L g = b, u in [0, 1], L >= 0.
  benchmark::RegisterBenchmark("lp_solve/seated maximum load (cases 1 and 8)",
                               [qps](benchmark::State& st) {
                                 std::vector<const Qp*> held;
                                 for (const Qp& q : *qps)
                                   if (q.feasible) held.push_back(&q);
                                 HandLoadLp lp;
                                 std::size_t i = 0;
                                 for (auto _ : st) {
                                   const Qp& q = *held[i++ % held.size()];
                                   benchmark::DoNotOptimize(max_hand_load(q.A, q.load_moment, q.b, lp));
                                 }
                               })
      ->Unit(benchmark::kMicrosecond)
      ->MinTime(opt.min_time)
      ->Repetitions(opt.repetitions)
      ->ReportAggregatesOnly(true);
  return qps;
}

// The reference cases on the 318-fascicle lumbar model, when it is present (else null).
std::shared_ptr<Large> register_lumbar_fascicles(const BenchOptions& opt) {
  // The reference cases on the 318-fascicle lumbar model, when it is present.
  std::shared_ptr<Large> large;
  {
    const std::string path = "studies/lumbar_fascicles.toml";  // run from the repository
    StudyDefinition study = std::filesystem::exists(path) ? read_study_file(path) : StudyDefinition{};
    if (!study.model_path.empty() && std::filesystem::exists(study.model_path)) {
      large = std::make_shared<Large>();
      large->study = study;
      large->model = std::make_shared<Model>(read_osim_file(study.model_path));
      large->setup = std::make_shared<SeatedSetup>(make_study_setup(*large->model, study));
      for (int id : {1, 8}) large->cases.push_back(build_case(*large->model, study, find_case(study, id)));
      register_posture_evaluation("posture_evaluation/lumbar fascicles (318)", large->model, large->setup, opt.min_time,
                                  opt.repetitions);
      for (int k : {0, 1})
        benchmark::RegisterBenchmark(("posture_solve/lumbar fascicles (318), case " + std::to_string(large->cases[k].id)).c_str(),
                                     [large, k](benchmark::State& st) {
                                       SeatedWorkspace ws(*large->model);
                                       int i = 0;
                                       for (auto _ : st) {
                                         const double pitch = (-25.0 + 5 * (i % 17)) * kDeg, roll = 5 * ((i / 17) % 5) * kDeg;
                                         ++i;
                                         const PostureSolution s =
                                             solve_posture(*large->model, *large->setup, large->cases[k], pitch, roll, ws);
                                         benchmark::DoNotOptimize(s.max_load);
                                       }
                                     })
            ->Unit(benchmark::kMicrosecond)
            ->MinTime(opt.min_time)
            ->Repetitions(opt.repetitions)
            ->ReportAggregatesOnly(true);
    }
  }
  return large;
}

void print_pose_figures(const std::vector<BenchModel>& cases, const std::vector<std::unique_ptr<Model>>& models,
                        MedianReporter& reporter) {
  // No section without a model in it (the reference models absent, no --model).
  if (!cases.empty())
    std::cout << "\nOne full pose evaluation (kinematics, every muscle length, moment arms about every free "
                 "coordinate, generalized gravity), median on one core:\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double us = reporter.median_us["pose_evaluation/" + cases[i].label];
    std::cout << "  " << std::left << std::setw(40) << cases[i].label << std::right << std::setw(10) << std::fixed
              << std::setprecision(2) << us << " us";
    if (cases[i].target_us > 0)
      std::cout << "   target <= " << cases[i].target_us << " us  " << (us <= cases[i].target_us ? "met" : "MISSED");
    std::cout << "   (" << models[i]->muscles.size() << " muscles, " << models[i]->free_coordinates().size()
              << " free coordinates)\n";
  }
  const double seated_us = reporter.median_us["posture_evaluation/seated trunk-hip model"];
  std::cout << "\nOne full posture evaluation of the seated model (posture to coordinates, kinematics, 36 lengths,\n"
               "joint-level moment arms, gravity, passive moments), median on one core:\n  "
            << std::left << std::setw(40) << "seated trunk-hip model" << std::right << std::setw(10) << std::fixed
            << std::setprecision(2) << seated_us << " us   target <= " << kSeatedTargetUs << " us  "
            << (seated_us <= kSeatedTargetUs ? "met" : "MISSED") << "\n";
}

// Whole studies, wall time on 2 threads (median of 3 runs): the reference study, and the
// lumbar-fascicle one with its per-posture figures when present.
void print_study_figures(const Model& seated, const Large* large, MedianReporter& reporter) {
  {  // The whole reference study on 2 threads (wall time, median of 3 runs).
    const StudyDefinition study = read_study_or_builtin("");
    const double median_seconds = median_of_3_seconds([&] {
      const StudyResult r = run_study(seated, study, {}, 2);
      benchmark::DoNotOptimize(r.cases.size());
    });
    std::cout << "Whole reference study (29 cases x 1701 postures: QP, constraint moments, maximum-load LP), 2 threads:\n  "
              << std::left << std::setw(40) << "wall time (median of 3)" << std::right << std::setw(10) << median_seconds
              << " s    target <= 2 s  " << (median_seconds <= 2.0 ? "met" : "MISSED") << "\n";
  }
  if (large) {
    std::cout << "\nThe reference cases on the 318-fascicle lumbar model (studies/lumbar_fascicles.toml), median on one core:\n";
    for (const char* n : {"posture_evaluation/lumbar fascicles (318)", "posture_solve/lumbar fascicles (318), case 1",
                          "posture_solve/lumbar fascicles (318), case 8"})
      std::cout << "  " << std::left << std::setw(56) << std::string(n).substr(std::string(n).find('/') + 1) << std::right
                << std::setw(10) << reporter.median_us[n] << " us"
                << (std::string(n).rfind("posture_s", 0) == 0 ? "  (QP + constraint moments + load LP)" : "") << "\n";
    const double median_seconds = median_of_3_seconds([&] {
      const StudyResult r = run_study(*large->model, large->study, {}, 2);
      benchmark::DoNotOptimize(r.cases.size());
    });
    std::cout << "  " << std::left << std::setw(56) << "whole study, 29 cases x 1701 postures, 2 threads (median of 3)"
              << std::right << std::setw(10) << median_seconds << " s    target <= 30 s  "
              << (median_seconds <= 30.0 ? "met" : "MISSED") << "\n";
  } else {
    std::cout << "\n(the 318-fascicle lumbar model is absent: its figures are skipped)\n";
  }
}

// A channel-set search (the study file's [select]), wall time on 2 threads (median of
// up to 3 runs), with what it solved.
void print_select_figure(const std::string& what, const Model& model, const StudyDefinition& study, int repetitions) {
  std::vector<double> seconds;
  SelectProof proof;
  long robust_qps = 0;
  for (int rep = 0; rep < std::min(3, repetitions); ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const SelectResult r = run_select(model, plan_study(model, study, {}), study.select, study.robustness, 2);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    proof = r.proof;
    robust_qps = r.robust_qps;
  }
  std::sort(seconds.begin(), seconds.end());
  const double median = seconds[seconds.size() / 2];
  const long qps = proof.own_qps + proof.relaxation_qps;
  const double verdicts = static_cast<double>(std::max(1L, proof.verdicts));
  std::cout << "  " << std::left << std::setw(40) << what << std::right << std::setw(10) << median << " s";
  if (what == "built-in seated model")  // the 10 s target is for the built-in model
    std::cout << "    target <= 10 s  " << (median <= 10.0 ? "met" : "MISSED");
  std::cout << "\n    " << proof.sets << " sets x " << proof.postures << " postures = " << proof.verdicts << " verdicts: " << qps
            << " QPs (" << std::setprecision(1) << 100.0 * static_cast<double>(qps) / verdicts << " %); "
            << 100.0 * static_cast<double>(proof.by_relaxation + proof.by_subset) / verdicts
            << " % of the verdicts proved without a QP of their own\n"
            << std::setprecision(2);
  if (study.select.robust_samples > 0)
    std::cout << "    and " << robust_qps << " QPs for " << study.select.robust_samples << " samples' searches\n";
}

void print_select_figures(const Model& seated, const Large* large, int repetitions) {
  const StudyDefinition study = read_study_or_builtin("");
  std::cout << "\nChannel-set search (select) over the reference candidates, " << study.select.min_per_side
            << " channels a side, the full grid, 2 threads (median of up to 3 runs):\n";
  print_select_figure("built-in seated model", seated, study, repetitions);
  StudyDefinition robust = study;  // the robust score over 4 of [robustness]'s samples: a search per sample
  robust.select.robust_samples = 4;
  print_select_figure("built-in, robust score, 4 samples", seated, robust, 1);
  if (large && large->study.select.present)
    print_select_figure("318-fascicle lumbar model", *large->model, large->study, repetitions);
}

// Hand-force polytopes of the reference study's [outputs] hand_force cases over the
// whole grid (sagittal polygons and directional forces, and the 3D polytopes), 2 threads.
void print_hand_force_figure(const Model& seated) {
  const StudyDefinition study = read_study_or_builtin("");
  HandForceStudy hf;
  const double median_seconds = median_of_3_seconds(
      [&] { hf = run_hand_force(seated, plan_study(seated, study, study.hand_force_cases), study.hand_force_cases, 2); });
  long postures = 0, vertices = 0, polytope_vertices = 0, polytope_lps = 0;
  for (const HandForceCase& c : hf.cases) {
    for (const HandForceAtPosture& at : c.grid) {
      ++postures;
      vertices += static_cast<long>(at.sagittal.vertices.size());
    }
    for (const HandForcePolytope& p : c.polytopes) {
      polytope_vertices += static_cast<long>(p.vertices.size());
      polytope_lps += p.lp_count;
    }
  }
  const double n = static_cast<double>(std::max(1L, postures));
  std::cout << "\nHand-force polytopes of the reference study's cases " << hf.cases.size() << " x "
            << hf.pitch_deg.size() * hf.roll_deg.size() << " postures (sagittal polygon, 5 directional LPs each; 3D at "
            << hf.polytope_postures_deg.size() << " postures), 2 threads:\n  " << std::left << std::setw(40)
            << "wall time (median of 3)" << std::right << std::setw(10) << median_seconds << " s\n    " << hf.support_lps
            << " support LPs; per polygon " << std::setprecision(1) << static_cast<double>(hf.support_lps - polytope_lps) / n
            << " LPs and " << static_cast<double>(vertices) / n << " vertices; per 3D polytope "
            << static_cast<double>(polytope_lps) /
                   static_cast<double>(std::max<std::size_t>(1, hf.cases.size() * hf.polytope_postures_deg.size()))
            << " LPs and "
            << static_cast<double>(polytope_vertices) /
                   static_cast<double>(std::max<std::size_t>(1, hf.cases.size() * hf.polytope_postures_deg.size()))
            << " vertices\n"
            << std::setprecision(2);
}

// [robustness] of the reference study: its samples x case 8 x the whole grid, 2 threads.
void print_robustness_figure(const Model& seated) {
  const StudyDefinition study = read_study_or_builtin("");
  RobustnessResult r;
  const double median_seconds =
      median_of_3_seconds([&] { r = run_robustness(seated, plan_study(seated, study, {8}), study.robustness, {8}, 2); });
  std::cout << "\nRobustness (Monte Carlo) of the reference study: " << r.samples << " samples x case 8 x "
            << r.pitch_deg.size() * r.roll_deg.size() << " postures (" << (r.cases.empty() ? 0 : r.cases[0].draw_labels.size())
            << " draws a sample), 2 threads:\n  " << std::left << std::setw(40) << "wall time (median of 3)" << std::right
            << std::setw(10) << median_seconds << " s    target <= 20 s  " << (median_seconds <= 20.0 ? "met" : "MISSED") << "\n";
}

// export-controller on the reference study's case 8, and the C99 runtime's lookups: at
// postures inside the region (bilinear) and outside it (the nearest-node scan), one core.
void print_controller_figure(const Model& seated) {
  const StudyDefinition study = read_study_or_builtin("");
  ControllerExport x;
  const double median_seconds =
      median_of_3_seconds([&] { x = export_controller(seated, plan_study(seated, study, {8}), study.controller, 8, 2); });
  const RuntimeTable runtime(x.table);
  std::vector<double> u(x.table.channels());
  double sink = 0;
  const auto per_call_ns = [&](double pitch_from, double pitch_span, long calls) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < calls; ++k) {
      const double f = static_cast<double>(k % 997) / 997.0;
      trunkfes_controller_excitation(&runtime.get(), pitch_from + pitch_span * f, 8.0 * f - 4.0, u.data(), nullptr);
      sink += u[0];
    }
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(calls);
  };
  const double inside = per_call_ns(-5.0, 30.0, 2000000), outside = per_call_ns(60.0, 10.0, 200000);
  std::cout << "\nexport-controller, reference study case 8 (" << x.table.region.size() << " nodes, " << x.error.cells_checked
            << " cells checked against the exact solve), 2 threads:\n  " << std::left << std::setw(40)
            << "wall time (median of 3)" << std::right << std::setw(10) << median_seconds << " s\n  " << std::left
            << std::setw(40) << "runtime lookup inside the region" << std::right << std::setw(10) << inside << " ns a call\n  "
            << std::left << std::setw(40) << "runtime lookup outside (nearest node)" << std::right << std::setw(10) << outside
            << " ns a call" << (sink < 0 ? " " : "") << "\n";
}

// The seated user in motion: case 8 held open loop at (10, 5) deg by the study's
// excitations for 10 s of simulated time in 10 ms controller steps, one core; the fixed-step
// integration (the default) against Simbody's error-controlled one.
void print_dynamics_figure(const Model& seated) {
  const StudyDefinition study = read_study_or_builtin("");
  const SeatedSetup setup = make_study_setup(seated, study);
  const Case c = build_case(seated, study, find_case(study, 8));
  SeatedWorkspace ws(seated);
  const PostureSolution held = solve_posture(seated, setup, c, 10 * kDeg, 5 * kDeg, ws, HandLoad::Skip);
  DynamicsInput hold;
  hold.excitation = held.excitation;
  const auto time_10_s = [&](Integrator integrator) {
    DynamicsSettings settings;
    settings.integrator = integrator;
    settings.dof_damping = 5.0;
    settings.accuracy = 1e-4;
    SeatedDynamics dyn(seated, setup, c, settings);
    return median_of_3_seconds([&] {
      dyn.start_at_posture(10 * kDeg, 5 * kDeg, held.excitation);
      for (int k = 0; k < 1000; ++k) dyn.advance(0.01, hold);
    });
  };
  const double fixed = time_10_s(Integrator::FixedStep), reference = time_10_s(Integrator::ErrorControlled);
  std::cout << "\nSeated forward dynamics (Simbody), case 8 held open loop, 10 s simulated in 10 ms steps, one core:\n  "
            << std::left << std::setw(40) << "fixed step (RK4, 5 ms; median of 3)" << std::right << std::setw(10) << fixed
            << " s    target <= 0.2 s  " << (fixed <= 0.2 ? "met" : "MISSED") << "\n  " << std::left << std::setw(40)
            << "error controlled (RKMerson 1e-4)" << std::right << std::setw(10) << reference << " s    (the reference)\n";
  // The closed loop (simulate's work after the table): 10 s held upright against a 20 N push at
  // the shoulders, the table and the feedback every 20 ms.
  const ControllerExport x = export_controller(seated, plan_study(seated, study, {8}), study.controller, 8, 1);
  Scenario push;
  push.name = "push";
  push.duration = 10.0;
  push.desired = {{0.0, 0.0, 0.0}};
  push.shoulder_push = {{0.5, 0.2, Vec3(20.0, 0.0, 0.0)}};
  const double closed = median_of_3_seconds([&] { simulate_closed_loop(seated, setup, x.table, push, {}, {}); });
  std::cout << "  " << std::left << std::setw(40) << "closed loop (table + PD, 50 Hz)" << std::right << std::setw(10) << closed
            << " s    target <= 0.2 s  " << (closed <= 0.2 ? "met" : "MISSED") << "\n";
}

// Our QP against IPOPT on the same QPs, in the same run.
void print_qp_comparison(const std::vector<Qp>& qps_list, MedianReporter& reporter) {
  const std::vector<Qp>* qps = &qps_list;
  const double qp_us = reporter.median_us["qp_solve/seated postures (cases 1 and 8)"];
  std::cout << "Median static-optimization QP solve on the seated model's postures (" << qps->size()
            << " QPs, cases 1 and 8, feasible and infeasible):\n  " << std::left << std::setw(40)
            << "ours (dual Newton + Goldfarb-Idnani)" << std::right << std::setw(10) << qp_us << " us   target <= 3 us  "
            << (qp_us <= 3.0 ? "met" : "MISSED") << "\n";
  {  // IPOPT on the same QPs, in the same run.
    QpWorkspace ws;
    std::vector<double> ipopt_us;
    double worst_rel = 0.0;
    int both = 0, verdicts_differ = 0;
    for (const Qp& q : *qps) {
      const auto t0 = std::chrono::steady_clock::now();
      const IpoptQpResult ip = solve_qp_ipopt(q.D, q.A, q.b);
      ipopt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      const QpResult ours = solve_qp(q.D, q.A, q.b, ws);
      const bool ip_ok = ip.solved && (q.A * ip.u - q.b).cwiseAbs().maxCoeff() <= 1e-7 * std::max(1.0, q.A.cwiseAbs().maxCoeff());
      if (ip_ok != (ours.status == QpStatus::Optimal)) ++verdicts_differ;
      if (ip_ok && ours.status == QpStatus::Optimal) {
        ++both;
        worst_rel = std::max(worst_rel, std::abs(ip.objective - ours.objective) / std::max(1e-9, std::abs(ours.objective)));
      }
    }
    std::sort(ipopt_us.begin(), ipopt_us.end());
    const double ipopt_median = ipopt_us[ipopt_us.size() / 2];
    std::cout << "  " << std::left << std::setw(40) << "IPOPT (tol 1e-12), same QPs" << std::right << std::setw(10)
              << ipopt_median << " us   ours " << std::setprecision(0) << ipopt_median / qp_us << std::setprecision(2)
              << "x faster (target >= 300x)  " << (ipopt_median / qp_us >= 300 ? "met" : "MISSED") << "\n"
              << "  objectives on the " << both << " QPs both solved: worst relative difference " << std::scientific << worst_rel
              << std::fixed << " (target <= 1e-6); verdicts differ on " << verdicts_differ << " of " << qps->size() << "\n";
  }
  const auto held = std::count_if(qps->begin(), qps->end(), [](const Qp& q) { return q.feasible; });
  std::cout << "Median maximum-load LP on the postures those QPs hold (" << held << " LPs):\n  " << std::left << std::setw(40)
            << "ours (bounded-variable primal simplex)" << std::right << std::setw(10)
            << reporter.median_us["lp_solve/seated maximum load (cases 1 and 8)"] << " us\n";
}

}  // namespace

void add_bench(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Speed figures: one full pose evaluation per model (median, one core)");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--model", o->models, "Extra .osim models to time (repeatable)");
  cmd->add_option("--min-time", o->min_time, "Seconds per repetition")->check(CLI::PositiveNumber);
  cmd->add_option("--repetitions", o->repetitions, "Repetitions (the median is reported)")->check(CLI::Range(1, 100));
  cmd->add_flag("--skip-select", o->skip_select, "Leave out the channel-set search (about 10 s a run)");
  cmd->callback([o] {
    std::vector<std::unique_ptr<Model>> models;
    const std::vector<BenchModel> cases = register_pose_evaluations(*o, models);
    // The seated model: one full posture evaluation (posture -> coordinates, kinematics, all
    // 36 lengths, joint-level moment arms, gravity and passive moments).
    auto seated = std::make_shared<Model>(load_model_or_builtin(""));
    const StudyDefinition reference = read_study_or_builtin("");
    auto seated_setup = std::make_shared<SeatedSetup>(make_study_setup(*seated, reference));
    const std::shared_ptr<std::vector<Qp>> qps = register_seated(*o, seated, reference, seated_setup);
    const std::shared_ptr<Large> large = register_lumbar_fascicles(*o);
    int argc = 1;
    char arg0[] = "trunkfes-bench";
    char* argv[] = {arg0, nullptr};
    benchmark::Initialize(&argc, argv);
    MedianReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    print_pose_figures(cases, models, reporter);
    print_study_figures(*seated, large.get(), reporter);
    if (!o->skip_select) print_select_figures(*seated, large.get(), o->repetitions);
    print_hand_force_figure(*seated);
    print_robustness_figure(*seated);
    print_controller_figure(*seated);
    print_dynamics_figure(*seated);
    print_qp_comparison(*qps, reporter);
  });
}

}  // namespace trunkfes::cli
