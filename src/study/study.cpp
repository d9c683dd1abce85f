#include <trunkfes/study/study.hpp>

#include <sstream>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/parallel_error.hpp>

namespace trunkfes {
namespace {

// Extent of the feasible region 4-connected to the nominal posture; `feasible` per grid index.
void connected_extent(CaseResult& r, const StudyResult& s, const std::vector<bool>& feasible) {
  const RegionExtent e = feasible_region_extent(s.pitch_deg, s.roll_deg, s.nominal_index, feasible);
  r.nominal_feasible = e.nominal_feasible;
  r.max_flexion_deg = e.max_flexion_deg;
  r.max_extension_deg = e.max_extension_deg;
  r.max_lateral_bend_deg = e.max_lateral_bend_deg;
}

// A grid posture outside the model's coordinate ranges, as an error naming the study file.
void check_grid_posture(const Model& model, const StudyPlan& plan, double pitch_deg, double roll_deg) {
  const std::string why = posture_range_error(model, plan.setup.configuration, pitch_deg * kDeg, roll_deg * kDeg);
  if (!why.empty()) throw InputError(plan.header.study.file + ": the posture grid leaves the model: " + why);
}

}  // namespace

void check_grid_inside_model(const Model& model, const StudyPlan& plan) {
  for (const double pitch : plan.header.pitch_deg)
    for (const double roll : plan.header.roll_deg) check_grid_posture(model, plan, pitch, roll);
}

std::vector<bool> connected_feasible_region(std::size_t pitches, std::size_t rolls, long nominal_index,
                                            const std::vector<bool>& feasible) {
  const long np = static_cast<long>(pitches), nr = static_cast<long>(rolls);
  std::vector<bool> seen(feasible.size(), false);
  if (!feasible[static_cast<std::size_t>(nominal_index)]) return seen;
  std::deque<long> todo{nominal_index};
  seen[static_cast<std::size_t>(nominal_index)] = true;
  while (!todo.empty()) {
    const long k = todo.front();
    todo.pop_front();
    const long ip = k / nr, ir = k % nr;
    const long next[4][2] = {{ip + 1, ir}, {ip - 1, ir}, {ip, ir + 1}, {ip, ir - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[0] >= np || n[1] < 0 || n[1] >= nr) continue;
      const long j = n[0] * nr + n[1];
      if (seen[static_cast<std::size_t>(j)] || !feasible[static_cast<std::size_t>(j)]) continue;
      seen[static_cast<std::size_t>(j)] = true;
      todo.push_back(j);
    }
  }
  return seen;
}

RegionExtent feasible_region_extent(const std::vector<double>& pitch_deg, const std::vector<double>& roll_deg, long nominal_index,
                                    const std::vector<bool>& feasible) {
  const std::size_t nr = roll_deg.size();
  RegionExtent r;
  r.nominal_feasible = feasible[static_cast<std::size_t>(nominal_index)];
  if (!r.nominal_feasible) {
    r.max_flexion_deg = r.max_extension_deg = r.max_lateral_bend_deg = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const std::vector<bool> region = connected_feasible_region(pitch_deg.size(), nr, nominal_index, feasible);
  double flex = 0, ext = 0, lat = 0;
  for (std::size_t k = 0; k < region.size(); ++k) {
    if (!region[k]) continue;
    flex = std::max(flex, pitch_deg[k / nr]);
    ext = std::max(ext, -pitch_deg[k / nr]);
    lat = std::max(lat, std::abs(roll_deg[k % nr]));
  }
  r.max_flexion_deg = flex;
  r.max_extension_deg = ext;
  r.max_lateral_bend_deg = lat;
  return r;
}

namespace {
// The ids a plan holds: those asked for (`every` when none), with case 1 first when not listed:
// it is always run, the reference feasible set.
std::vector<int> planned_case_ids(std::vector<int> ids, const std::vector<int>& every) {
  if (ids.empty()) ids = every;
  if (std::find(ids.begin(), ids.end(), 1) == ids.end()) ids.insert(ids.begin(), 1);
  return ids;
}
}  // namespace

StudyPlan plan_study(const Model& model, const StudySettings& study, const std::vector<int>& case_ids) {
  StudyPlan plan;
  StudyResult& res = plan.header;
  res.study = study;
  res.pitch_deg = study.pitch.values_deg();
  res.roll_deg = study.roll.values_deg();
  const int np = static_cast<int>(res.pitch_deg.size()), nr = static_cast<int>(res.roll_deg.size());
  if (np == 0 || nr == 0) throw InputError(study.file + ": the posture grid is empty");
  // Nominal posture: the grid point nearest to (0, 0), the nearest pitch with the nearest roll
  // (the first of equals: the grid's row-major order).
  auto nearest_zero = [](const std::vector<double>& v) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < v.size(); ++i)
      if (std::abs(v[i]) < std::abs(v[k])) k = i;
    return k;
  };
  const std::size_t ip0 = nearest_zero(res.pitch_deg), ir0 = nearest_zero(res.roll_deg);
  const double best_d = std::hypot(res.pitch_deg[ip0], res.roll_deg[ir0]);
  const long best = static_cast<long>(ip0) * nr + static_cast<long>(ir0);
  // Every region and load "at nominal" is about (0, 0) itself: a grid without it would answer for
  // another posture under that name.
  if (best_d > 1e-9)
    throw InputError(study.file +
                     ": the posture grid does not contain the nominal posture (pitch 0, roll 0); "
                     "its nearest point is " +
                     std::to_string(best_d) + " deg away (choose from/step so 0 is on both axes)");
  res.nominal_index = best;

  std::vector<int> every;
  for (const auto& c : study.cases) every.push_back(c.id);
  for (int id : planned_case_ids(case_ids, every)) {
    CaseResult cr;
    cr.c = build_case(model, study, find_case(study, id));
    res.cases.push_back(std::move(cr));
  }
  plan.setup = make_study_setup(model, study);
  for (const auto& l : plan.setup.coupled_levels) res.coupled_levels.push_back(l.name);
  for (const auto& d : plan.setup.dofs) res.dof_names.push_back(d.name);
  return plan;
}

StudyPlan plan_subset(const StudyPlan& plan, const std::vector<int>& case_ids) {
  std::vector<int> every;
  for (const auto& c : plan.header.cases) every.push_back(c.c.id);
  StudyPlan sub = plan;  // the grid, names and setup as they are; the cases chosen below
  sub.header.cases.clear();
  for (int id : planned_case_ids(case_ids, every)) sub.header.cases.push_back(find_case_result(plan.header, id));
  return sub;
}

long default_block_postures(std::size_t cases) {
  return std::max(16L, 8192L / static_cast<long>(std::max<std::size_t>(1, cases)));
}

namespace {

// Every field of a solution, in one order, handed to `v` (flag, number, vector, ints, matrix): the
// one list that packing and unpacking share.
template <class Solution, class Visitor>
void visit_fields(Solution& p, Visitor& v) {
  v.flag(p.feasible);
  v.flag(p.inconsistent_rows);
  v.number(p.trunk_pitch);
  v.number(p.trunk_roll);
  v.number(p.objective);
  v.number(p.max_load);
  v.flag(p.max_load_unbounded);
  v.vector(p.required_moment);
  v.vector(p.gravity_moment);
  v.vector(p.passive_moment);
  v.vector(p.excitation);
  v.vector(p.force);
  v.ints(p.at_upper_bound);
  v.ints(p.at_lower_bound);
  v.matrix(p.constraint_moment);
  v.matrix(p.constraint_passive);
}

// A solution as doubles (integers and flags exactly; sizes before contents), for BlockShare::gather.
struct Packer {
  std::vector<double>& out;
  void flag(bool b) { out.push_back(b ? 1.0 : 0.0); }
  void number(double x) { out.push_back(x); }
  void vector(const Eigen::VectorXd& v) {
    out.push_back(static_cast<double>(v.size()));
    out.insert(out.end(), v.data(), v.data() + v.size());
  }
  void ints(const std::vector<int>& v) {
    out.push_back(static_cast<double>(v.size()));
    for (int i : v) out.push_back(i);
  }
  void matrix(const Eigen::MatrixXd& m) {
    out.push_back(static_cast<double>(m.rows()));
    out.push_back(static_cast<double>(m.cols()));
    out.insert(out.end(), m.data(), m.data() + m.size());
  }
};

// The solution a Packer wrote at `at`; advances `at` past it.
struct Unpacker {
  const std::vector<double>& in;
  std::size_t& at;
  double next() {
    if (at >= in.size()) throw SolverError("internal error: a gathered block of solutions is shorter than its postures");
    return in[at++];
  }
  Eigen::Index count() { return static_cast<Eigen::Index>(next()); }
  void flag(bool& b) { b = next() != 0.0; }
  void number(double& x) { x = next(); }
  void vector(Eigen::VectorXd& v) {
    v.resize(count());
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = next();
  }
  void ints(std::vector<int>& v) {
    v.resize(static_cast<std::size_t>(count()));
    for (int& i : v) i = static_cast<int>(next());
  }
  void matrix(Eigen::MatrixXd& m) {
    const Eigen::Index r = count(), c = count();
    m.resize(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = next();
  }
};

// Every process's solutions of the block onto process 0 (each solved those of its share).
void gather_block(const BlockShare& share, long first, std::vector<std::vector<PostureSolution>>& solved) {
  const long count = static_cast<long>(solved.front().size());
  std::vector<double> mine;
  for (long i = 0; i < count; ++i)
    if ((first + i) % share.count == share.index)
      for (const auto& c : solved) {
        Packer packer{mine};
        visit_fields(c[static_cast<std::size_t>(i)], packer);
      }
  const std::vector<std::vector<double>> all = share.gather(mine);
  if (all.empty()) return;  // not process 0
  std::vector<std::size_t> at(all.size(), 0);
  for (long i = 0; i < count; ++i) {
    const auto owner = static_cast<std::size_t>((first + i) % share.count);
    for (auto& c : solved) {
      Unpacker unpacker{all[owner], at[owner]};
      visit_fields(c[static_cast<std::size_t>(i)], unpacker);
    }
  }
}

}  // namespace

StudyResult run_study_streamed(const Model& model, const StudyPlan& plan, int threads, const PostureBlockSink& sink,
                               const std::function<void(long, long)>& progress, long block_postures, const BlockShare& share) {
  if (share.count < 1 || share.index < 0 || share.index >= share.count)
    throw InputError("study: process " + std::to_string(share.index) + " of " + std::to_string(share.count) + " does not exist");
  StudyResult res = plan.header;
  const SeatedSetup& setup = plan.setup;
  const int nr = static_cast<int>(res.roll_deg.size());
  check_grid_inside_model(model, plan);  // before any solve: refused, not half solved
  // One posture evaluation (geometry, gravity, passive moments) serves every case.
  const long per_case = static_cast<long>(res.pitch_deg.size()) * nr;
  const std::size_t ncases = res.cases.size();
  const long total = per_case * static_cast<long>(ncases);
  const long block = block_postures > 0 ? block_postures : default_block_postures(ncases);
  // What the summaries need, kept as the blocks go by: 1 bit per posture and case.
  std::vector<std::vector<bool>> feasible(ncases, std::vector<bool>(static_cast<std::size_t>(per_case), false));
  for (CaseResult& cr : res.cases) cr.max_load = 0;
  std::vector<std::vector<PostureSolution>> solved(ncases);
  long done = 0;
  ParallelError error;
  // The team size is this region's own (num_threads), never the process-wide setting.
  const int team = threads > 0 ? threads : omp_get_max_threads();
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(team, model);
  std::vector<PostureSolution> evaluations(workspaces.size());
  for (long first = 0; first < per_case; first += block) {
    const long count = std::min(block, per_case - first);
    for (auto& v : solved) v.resize(static_cast<std::size_t>(count));
#pragma omp parallel num_threads(team)
    {
      SeatedWorkspace& ws = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
      PostureSolution& evaluated = evaluations[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 4)
      for (long i = 0; i < count; ++i) {
        const long g = first + i;
        if (g % share.count != share.index) continue;  // another process's posture
        const int ip = static_cast<int>(g / nr), ir = static_cast<int>(g % nr);
        try {
          evaluate_seated_posture(model, setup, res.pitch_deg[ip] * kDeg, res.roll_deg[ir] * kDeg, ws, evaluated);
          for (std::size_t c = 0; c < ncases; ++c) {
            PostureSolution& sol = solved[c][static_cast<std::size_t>(i)];
            sol = evaluated;
            solve_evaluated_posture(model, setup, res.cases[c].c, ws, sol);
          }
        } catch (...) {
          error.record(g);
        }
      }
    }
    error.rethrow();
    if (share.gather) gather_block(share, first, solved);
    // Summaries in grid order (serial): the first posture of the largest load wins ties.
    for (std::size_t c = 0; c < ncases; ++c) {
      CaseResult& cr = res.cases[c];
      for (long i = 0; i < count; ++i) {
        const long g = first + i;
        const PostureSolution& p = solved[c][static_cast<std::size_t>(i)];
        if (g == res.nominal_index) cr.load_at_nominal = p.max_load;
        if (!p.feasible) continue;
        feasible[c][static_cast<std::size_t>(g)] = true;
        ++cr.feasible_count;
        if (p.max_load > cr.max_load) {
          cr.max_load = p.max_load;
          cr.max_load_pitch_deg = res.pitch_deg[static_cast<std::size_t>(g / nr)];
          cr.max_load_roll_deg = res.roll_deg[static_cast<std::size_t>(g % nr)];
        }
      }
    }
    if (sink) sink(first, solved);
    done += count * static_cast<long>(ncases);
    if (progress) progress(done, total);
  }
  int case1_feasible = 0;
  for (const auto& c : res.cases)
    if (c.c.id == 1) case1_feasible = c.feasible_count;
  for (std::size_t c = 0; c < ncases; ++c) {
    CaseResult& cr = res.cases[c];
    cr.feasible_percent_of_case1 = case1_feasible > 0 ? 100.0 * cr.feasible_count / case1_feasible : 0.0;
    connected_extent(cr, res, feasible[c]);
  }
  return res;
}

double measure_seconds_per_posture(const Model& model, const StudyPlan& plan, int samples) {
  const StudyResult& res = plan.header;
  const long per_case = static_cast<long>(res.pitch_deg.size() * res.roll_deg.size());
  const long n = std::min<long>(samples, per_case);
  SeatedWorkspace ws(model);
  PostureSolution evaluated, sol;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nr = res.roll_deg.size();
  for (long s = 0; s < n; ++s) {
    const long g = n > 1 ? s * (per_case - 1) / (n - 1) : 0;
    const double pitch = res.pitch_deg[static_cast<std::size_t>(g) / nr], roll = res.roll_deg[static_cast<std::size_t>(g) % nr];
    check_grid_posture(model, plan, pitch, roll);  // the run's own check, with its message
    evaluate_seated_posture(model, plan.setup, pitch * kDeg, roll * kDeg, ws, evaluated);
    for (const CaseResult& cr : res.cases) {
      sol = evaluated;
      solve_evaluated_posture(model, plan.setup, cr.c, ws, sol);
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(std::max(1L, n));
}

PostureTiming measure_posture_timing(const Model& model, const StudyPlan& plan, int samples) {
  const StudyResult& res = plan.header;
  const long per_case = static_cast<long>(res.pitch_deg.size() * res.roll_deg.size());
  const long n = std::max(1L, std::min<long>(samples, per_case));
  SeatedWorkspace ws(model);
  PostureSolution evaluated;
  PostureTiming t;
  const std::size_t nr = res.roll_deg.size();
  constexpr int kRepeats = 10;  // a QP is a few microseconds: timed over several
  for (long s = 0; s < n; ++s) {
    const long g = n > 1 ? s * (per_case - 1) / (n - 1) : 0;
    const double pitch = res.pitch_deg[static_cast<std::size_t>(g) / nr], roll = res.roll_deg[static_cast<std::size_t>(g) % nr];
    check_grid_posture(model, plan, pitch, roll);
    const auto t0 = std::chrono::steady_clock::now();
    evaluate_seated_posture(model, plan.setup, pitch * kDeg, roll * kDeg, ws, evaluated);
    const auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < kRepeats; ++r)
      for (const CaseResult& cr : res.cases) holds_evaluated_posture(cr.c, evaluated, ws);
    const auto t2 = std::chrono::steady_clock::now();
    t.evaluate_seconds += std::chrono::duration<double>(t1 - t0).count();
    t.qp_seconds += std::chrono::duration<double>(t2 - t1).count() /
                    (kRepeats * static_cast<double>(std::max<std::size_t>(1, res.cases.size())));
  }
  t.evaluate_seconds /= static_cast<double>(n);
  t.qp_seconds /= static_cast<double>(n);
  return t;
}

double estimated_streaming_bytes(const Model& model, const StudyPlan& plan, long block_postures) {
  const StudyResult& res = plan.header;
  const double per_case = static_cast<double>(res.pitch_deg.size() * res.roll_deg.size());
  const std::size_t ncases = res.cases.size();
  const long block = block_postures > 0 ? block_postures : default_block_postures(ncases);
  // A solution: its vectors (3 per DOF, excitations, bound lists, a force per muscle) and two
  // matrices of 3 per coupled level, each with about 48 bytes of heap overhead.
  const double dofs = static_cast<double>(res.dof_names.size()), levels = static_cast<double>(res.coupled_levels.size());
  const double muscles = static_cast<double>(model.muscles.size());
  double solutions = 0.0;
  for (const CaseResult& cr : res.cases) {
    const double channels = static_cast<double>(cr.c.channels.size());
    solutions += sizeof(PostureSolution) + 8.0 * (3 * dofs + 2 * channels + muscles + 6 * levels) + 48.0 * 8;
  }
  return static_cast<double>(block) * solutions + per_case * static_cast<double>(ncases) / 8.0;
}

StudyResult run_study_summaries(const Model& model, const StudyPlan& plan, int threads) {
  return run_study_streamed(model, plan, threads, [](long, std::vector<std::vector<PostureSolution>>&) {});
}

StudyResult run_study_summaries(const Model& model, const StudySettings& study, const std::vector<int>& case_ids, int threads) {
  return run_study_summaries(model, plan_study(model, study, case_ids), threads);
}

const CaseResult& find_case_result(const StudyResult& result, int id) {
  for (const CaseResult& c : result.cases)
    if (c.c.id == id) return c;
  throw InputError(result.study.file + ": case " + std::to_string(id) + " is not in this run");
}

StudyResult run_study(const Model& model, const StudySettings& study, const std::vector<int>& case_ids, int threads,
                      const std::function<void(long, long)>& progress) {
  return run_study(model, plan_study(model, study, case_ids), threads, progress);
}

StudyResult run_study(const Model& model, const StudyPlan& plan, int threads, const std::function<void(long, long)>& progress) {
  std::vector<std::vector<PostureSolution>> grids(plan.header.cases.size());
  StudyResult res = run_study_streamed(
      model, plan, threads,
      [&](long, std::vector<std::vector<PostureSolution>>& block) {
        for (std::size_t c = 0; c < block.size(); ++c)
          grids[c].insert(grids[c].end(), std::make_move_iterator(block[c].begin()), std::make_move_iterator(block[c].end()));
      },
      progress);
  for (std::size_t c = 0; c < grids.size(); ++c) res.cases[c].grid = std::move(grids[c]);
  return res;
}

MotionFrames motion_frames(const Model& model, const StudyPlan& plan, const RecordedMotion& motion,
                           const std::string& pitch_column, const std::string& roll_column) {
  const std::string& motion_label = motion.label;
  const SeatedSetup& setup = plan.setup;
  // Units are never guessed: the file says, or the caller does.
  if (!motion.angles)
    throw InputError(motion_label +
                     ": no 'inDegrees' line in the header, so its angles' unit is unknown "
                     "(add inDegrees=yes or inDegrees=no, or say --degrees or --radians)");
  const bool in_degrees = *motion.angles == AngleUnit::Degrees;
  const double unit = in_degrees ? kDeg : 1.0;
  // An angle beyond a full turn cannot be meant in radians: degrees mislabelled.
  auto angle = [&](std::size_t row, std::size_t column) {
    const double v = motion.rows[row][column];
    if (!in_degrees && std::abs(v) > 2.0 * std::numbers::pi) {
      std::ostringstream os;
      os << motion_label << ": row " << row + 1 << " (time " << motion.rows[row][0] << "), column '" << motion.columns[column]
         << "': " << v << " is beyond 2 pi, impossible in radians (inDegrees=no); degrees? say inDegrees=yes or --degrees";
      throw InputError(os.str());
    }
    return v * unit;
  };
  auto find_column = [&](const std::string& label) {
    const auto it = std::find(motion.columns.begin(), motion.columns.end(), label);
    return it == motion.columns.end() ? -1 : static_cast<int>(it - motion.columns.begin());
  };
  MotionFrames out;
  const int kp = find_column(pitch_column), kr = find_column(roll_column);
  if (kp >= 0 && kr >= 0) {
    for (std::size_t i = 0; i < motion.rows.size(); ++i) {
      out.pitch.push_back(angle(i, static_cast<std::size_t>(kp)));
      out.roll.push_back(angle(i, static_cast<std::size_t>(kr)));
    }
  } else {
    // No pitch/roll columns: the motion holds model coordinates (an inverse-kinematics result).
    // Each frame's posture is what the study's [seated] sums give for them; recorded values of
    // coupled coordinates are kept as recorded.
    std::vector<std::pair<std::size_t, int>> columns;  // motion column -> coordinate
    for (std::size_t k = 1; k < motion.columns.size(); ++k)
      if (const int c = model.find_coordinate(motion.columns[k]); c >= 0) columns.push_back({k, c});
    const SeatedConfiguration& cfg = setup.configuration;
    if (std::none_of(columns.begin(), columns.end(), [&](const auto& col) { return measures_posture(model, cfg, col.second); })) {
      std::string present;
      for (const auto& c : motion.columns) present += (present.empty() ? "" : ", ") + c;
      throw InputError(motion_label + ": no column '" + (kp < 0 ? pitch_column : roll_column) +
                       "', and no column names a coordinate of the study's posture angles (columns: " + present + ")");
    }
    out.from_coordinates = true;
    for (std::size_t i = 0; i < motion.rows.size(); ++i) {
      std::vector<std::pair<int, double>> recorded;
      recorded.reserve(columns.size());
      for (const auto& [k, c] : columns)
        recorded.push_back({c, opensim_reads_as_degrees(model, c) ? angle(i, k) : motion.rows[i][k]});
      const TrunkPosture tp = posture_of_recorded(model, cfg, recorded);
      out.recorded.push_back(tp);
      out.pitch.push_back(tp.pitch);
      out.roll.push_back(tp.roll);
    }
  }
  // Every frame must be a posture the model covers: checked before the solves
  // (a motion that leaves the model is refused, not half solved).
  for (std::size_t f = 0; f < out.pitch.size(); ++f) {
    const std::string why = posture_range_error(model, setup.configuration, out.pitch[f], out.roll[f]);
    if (!why.empty()) {
      std::ostringstream os;
      os << motion_label << ": frame " << f + 1 << " (time " << motion.rows[f][0] << "): " << why;
      throw InputError(os.str());
    }
  }
  for (const auto& r : motion.rows) out.time.push_back(r.empty() ? 0.0 : r[0]);
  return out;
}

TrackedMotion track_motion(const Model& model, const StudyPlan& plan, int case_id, const MotionFrames& frames, int threads) {
  if (frames.pitch.size() != frames.time.size() || frames.roll.size() != frames.time.size())
    throw InputError("track_motion: " + std::to_string(frames.time.size()) + " times but " + std::to_string(frames.pitch.size()) +
                     " pitches and " + std::to_string(frames.roll.size()) + " rolls");
  TrackedMotion out;
  out.c = find_case_result(plan.header, case_id).c;
  const SeatedSetup& setup = plan.setup;
  out.time = frames.time;
  out.from_coordinates = frames.from_coordinates;
  out.recorded = frames.recorded;
  for (const TrunkPosture& r : out.recorded)
    out.worst_pelvic_pitch_difference =
        std::max(out.worst_pelvic_pitch_difference,
                 std::abs(r.pelvic_pitch - r.pitch / (1.0 + setup.configuration.lumbar_to_pelvic_ratio)));
  ParallelError error;
  const long n = static_cast<long>(frames.time.size());
  out.frames.resize(frames.time.size());
  const int team = threads > 0 ? threads : omp_get_max_threads();
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(team, model);
#pragma omp parallel num_threads(team)
  {
    SeatedWorkspace& ws = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 16)
    for (long f = 0; f < n; ++f) {
      const auto i = static_cast<std::size_t>(f);
      try {
        out.frames[i] = solve_posture(model, setup, out.c, frames.pitch[i], frames.roll[i], ws);
      } catch (...) {
        error.record(f);
      }
    }
  }
  error.rethrow();
  return out;
}

std::vector<double> muscle_excitations(const Case& c, const PostureSolution& s, std::size_t muscles) {
  std::vector<double> u(muscles, 0.0);
  if (!s.feasible) return u;
  for (std::size_t k = 0; k < c.channels.size(); ++k)
    for (int m : c.channels[k].muscles) u[static_cast<std::size_t>(m)] = s.excitation[static_cast<Eigen::Index>(k)];
  return u;
}

std::vector<CriterionRun> run_criteria_comparison(const Model& model, const StudyPlan& plan,
                                                  const std::vector<RecruitmentCriterion>& compare_criteria,
                                                  const std::vector<int>& case_ids, int threads) {
  const RecruitmentCriterion own = plan.header.study.criterion;
  std::vector<RecruitmentCriterion> criteria = {own};
  for (RecruitmentCriterion c : compare_criteria)
    if (c != own) criteria.push_back(c);
  std::vector<CriterionRun> runs;
  for (RecruitmentCriterion c : criteria) {
    StudyPlan under = plan_subset(plan, case_ids);
    under.header.study.criterion = c;
    under.setup.criterion = c;
    StudyResult r = run_study(model, under, threads);
    std::erase_if(r.cases, [&](const CaseResult& cr) {  // case 1 runs with any study; kept only when asked for
      return std::find(case_ids.begin(), case_ids.end(), cr.c.id) == case_ids.end();
    });
    runs.push_back({c, std::move(r)});
  }
  return runs;
}

}  // namespace trunkfes
