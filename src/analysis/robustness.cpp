// Monte Carlo over uncertain parameters (robustness.hpp): each posture evaluated once, each sample
// rebuilding only its moments.
#include <trunkfes/analysis/robustness.hpp>

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/parallel_error.hpp>
#include <trunkfes/statics/statics.hpp>

namespace trunkfes {

double summary_value(const RobustnessSummary& s, int which) {
  switch (which) {
    case 0:
      return s.feasible_percent_of_grid;
    case 1:
      return s.max_flexion_deg;
    case 2:
      return s.max_extension_deg;
    case 3:
      return s.max_lateral_bend_deg;
    default:
      return s.load_at_nominal;
  }
}

Band percentile_band(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  Band b;
  b.defined = static_cast<int>(v.size());
  if (v.empty()) {
    b.p5 = b.median = b.p95 = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
  std::sort(v.begin(), v.end());
  auto at = [&](double p) {
    const double h = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  b.p5 = at(0.05);
  b.median = at(0.5);
  b.p95 = at(0.95);
  return b;
}

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): sample s's own stream, whatever thread draws it.
class SampleStream {
 public:
  SampleStream(std::uint64_t seed, long sample)
      : state_(seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(sample + 1))) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {                                                           // Box-Muller
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::uint64_t state_;
};

// A parameter against the model: the index groups drawn apart (muscles or bodies; one group of
// the hand points for hand_load_position).
struct ResolvedParameter {
  UncertainParameter p;
  std::vector<std::vector<int>> groups;
  std::vector<std::string> labels;
};

// For case `c` (per = "channel" draws one value per channel of it; without a case, an error).
std::vector<ResolvedParameter> resolve_parameters(const Model& model, const StudySettings& study,
                                                  const RobustnessSettings& settings, const Case* c) {
  std::vector<ResolvedParameter> out;
  std::set<std::pair<int, int>> taken;  // (kind, muscle): a muscle in two strength parameters
  for (std::size_t n = 0; n < settings.parameters.size(); ++n) {
    const UncertainParameter& p = settings.parameters[n];
    const std::string key = study.file + ": robustness.parameter " + std::to_string(n + 1) + " (" + p.name + ")";
    ResolvedParameter r{p, {}, {}};
    // Scales multiply and shifts add where parameters overlap (body mass and trunk mass, say); a
    // strength replaces the subject's, so a muscle may have one.
    auto claim = [&](int index, const std::string& what) {
      if (p.kind == UncertainKind::Strength && !taken.insert({static_cast<int>(p.kind), index}).second)
        throw InputError(key + ": " + what + " is already in another " + kUncertainKindNames[static_cast<int>(p.kind)] +
                         " parameter");
    };
    if (p.kind == UncertainKind::Strength || p.kind == UncertainKind::MomentArm) {
      const std::vector<std::string>& segments = p.segments.empty() ? study.segment_order : p.segments;
      std::vector<int> all;
      for (const std::string& seg : segments) {
        std::vector<int> of_segment;
        for (const std::string& side : study.sides) {
          const std::vector<int> m = segment_muscles(model, study, seg, side);
          of_segment.insert(of_segment.end(), m.begin(), m.end());
        }
        for (int i : of_segment) {
          claim(i, "muscle " + model.muscles[static_cast<std::size_t>(i)].name);
          if (p.per == DrawPer::Each) {
            r.groups.push_back({i});
            r.labels.push_back(p.name + ":" + model.muscles[static_cast<std::size_t>(i)].name);
          }
        }
        if (p.per == DrawPer::Segment) {
          r.groups.push_back(of_segment);
          r.labels.push_back(p.name + ":" + seg);
        }
        all.insert(all.end(), of_segment.begin(), of_segment.end());
      }
      if (p.per == DrawPer::All) {
        r.groups.push_back(all);
        r.labels.push_back(p.name);
      }
      if (p.per == DrawPer::Channel) {  // each of the case's channels: its muscles among the parameter's
        if (!c) throw InputError(key + ": per = \"channel\" draws for a case's channels; this search has no case");
        for (const Channel& ch : c->channels) {
          std::vector<int> mine;
          for (int i : ch.muscles)
            if (std::find(all.begin(), all.end(), i) != all.end()) mine.push_back(i);
          if (mine.empty()) continue;
          r.groups.push_back(mine);
          r.labels.push_back(p.name + ":" + ch.name);
        }
      }
    } else if (p.kind == UncertainKind::Mass || p.kind == UncertainKind::MassCenterHeight) {
      std::vector<int> bodies;
      if (p.bodies.empty())
        for (std::size_t b = 1; b < model.bodies.size(); ++b) bodies.push_back(static_cast<int>(b));
      for (const std::string& name : p.bodies) {
        const auto it = std::find_if(model.bodies.begin(), model.bodies.end(), [&](const Body& b) { return b.name == name; });
        if (it == model.bodies.end() || it == model.bodies.begin())
          throw InputError(key + ": the model has no body '" + name + "' (ground cannot vary)");
        bodies.push_back(static_cast<int>(it - model.bodies.begin()));
      }
      for (int b : bodies) {
        claim(b, "body " + model.bodies[static_cast<std::size_t>(b)].name);
        if (p.per == DrawPer::Each) {
          r.groups.push_back({b});
          r.labels.push_back(p.name + ":" + model.bodies[static_cast<std::size_t>(b)].name);
        }
      }
      if (p.per == DrawPer::All) {
        r.groups.push_back(bodies);
        r.labels.push_back(p.name);
      }
    } else {
      claim(p.axis, std::string("axis ") + static_cast<char>('x' + p.axis));
      r.groups.push_back({p.axis});
      r.labels.push_back(p.name);
    }
    out.push_back(std::move(r));
  }
  return out;
}

// Why every strength and moment-arm scale at its lower bound is not the exact worst case for case
// c, or "" when it is: it is when each channel's muscles share their draws (then each channel's
// moment column only scales, and the set held only grows with it) and nothing else varies.
std::string worst_case_inexact_reason(const std::vector<ResolvedParameter>& params, const Case& c) {
  for (const ResolvedParameter& r : params) {
    if (r.p.kind != UncertainKind::Strength && r.p.kind != UncertainKind::MomentArm)
      return "'" + r.p.name + "' varies more than strengths and moment arms, which no corner of the intervals orders";
    for (const Channel& ch : c.channels) {
      long group = -2;  // the channel's draw group in r (-1: none)
      for (int i : ch.muscles) {
        long mine = -1;
        for (std::size_t g = 0; g < r.groups.size(); ++g)
          if (std::find(r.groups[g].begin(), r.groups[g].end(), i) != r.groups[g].end()) mine = static_cast<long>(g);
        if (group != -2 && mine != group)
          return "'" + r.p.name + "' draws the muscles of channel " + ch.name +
                 " apart, and then a channel's moment turns as well as scales";
        group = mine;
      }
    }
  }
  return "";
}

// The parameters of one run, per muscle and body.
struct ModelVariation {
  std::vector<double> strength, arm_scale;    // per muscle
  std::vector<double> mass_scale, com_shift;  // per body (m)
  Vec3 hand_shift = Vec3::Zero();             // m, along the hand point's body axes
  bool moves_gravity = false;                 // some body's mass or centre differs from the model's
};

ModelVariation nominal_variation(const Model& model, const SeatedSetup& setup) {
  ModelVariation v;
  v.strength.assign(model.muscles.size(), setup.subject.stimulated_force_factor);
  v.arm_scale.assign(model.muscles.size(), 1.0);
  v.mass_scale.assign(model.bodies.size(), 1.0);
  v.com_shift.assign(model.bodies.size(), 0.0);
  return v;
}

void set_group(const ResolvedParameter& r, std::size_t g, double value, ModelVariation& v) {
  for (int i : r.groups[g]) {
    const auto k = static_cast<std::size_t>(i);
    switch (r.p.kind) {
      case UncertainKind::Strength:
        v.strength[k] = value;
        break;
      case UncertainKind::MomentArm:
        v.arm_scale[k] *= value;
        break;
      case UncertainKind::Mass:
        v.mass_scale[k] *= value;
        v.moves_gravity = true;
        break;
      case UncertainKind::MassCenterHeight:
        v.com_shift[k] += value;
        v.moves_gravity = true;
        break;
      case UncertainKind::HandLoadPosition:
        v.hand_shift[i] += value;
        break;
    }
  }
}

double draw(const UncertainParameter& p, SampleStream& rng) {
  if (p.distribution == Distribution::Uniform) return p.low + (p.high - p.low) * rng.uniform();
  if (p.sd == 0.0 || p.low == p.high) return std::clamp(p.mean, p.low, p.high);
  for (int tries = 0; tries < 100000; ++tries) {  // truncated to the range by rejection
    const double x = p.mean + p.sd * rng.normal();
    if (x >= p.low && x <= p.high) return x;
  }
  return p.mean;  // a window far in the tail (never met by a mean inside the range)
}

// Gravity's moment about each DOF of body b's weight acting at `point` (ground), as
// seated_gravity_joint_level takes it (relative to the seat).
void body_weight_moment(const Model& model, const SeatedSetup& s, const KinematicsWorkspace& kin, int b, const Vec3& point,
                        Eigen::VectorXd& Q, Eigen::Ref<Eigen::VectorXd> out) {
  const Vec3 F = model.bodies[static_cast<std::size_t>(b)].mass * seat_gravity(model, s, kin);
  Q.setZero(kin.coordinate_jacobian.cols());
  add_point_force_generalized_force(model, kin, b, point, F, 1.0, Q);
  if (s.seat_body != 0) add_point_force_generalized_force(model, kin, s.seat_body, point, F, -1.0, Q);
  for (std::size_t j = 0; j < s.dofs.size(); ++j) out[static_cast<Eigen::Index>(j)] = s.dofs[j].direction.of(Q);
}

}  // namespace

void posture_basis(const Model& model, const SeatedSetup& s, const SeatedWorkspace& ws, const PostureSolution& sol, bool gravity,
                   PostureBasis& basis) {
  const auto nd = static_cast<Eigen::Index>(s.dofs.size());
  const std::size_t nm = model.muscles.size(), nb = model.bodies.size();
  basis.moment_arm.resize(nd, static_cast<Eigen::Index>(nm));
  basis.max_active.resize(nm);
  for (std::size_t i = 0; i < nm; ++i) {
    basis.max_active[i] =
        musculotendon_state(model.muscles[i], ws.pose.geometry.length[static_cast<Eigen::Index>(i)]).max_active_force;
    for (Eigen::Index j = 0; j < nd; ++j)
      basis.moment_arm(j, static_cast<Eigen::Index>(i)) =
          dof_moment_arm(ws.pose.geometry, s.dofs[static_cast<std::size_t>(j)], static_cast<int>(i));
  }
  basis.required = sol.required_moment;
  if (!gravity) return;
  basis.gravity.setZero(nd, static_cast<Eigen::Index>(nb));
  basis.com_slope.setZero(nd, static_cast<Eigen::Index>(nb));
  Eigen::VectorXd Q, shifted(nd);
  for (std::size_t b = 1; b < nb; ++b) {
    const Transform& X = ws.pose.kin.body_in_ground[b];
    const Vec3 c = X.apply(model.bodies[b].mass_center);
    body_weight_moment(model, s, ws.pose.kin, static_cast<int>(b), c, Q, basis.gravity.col(static_cast<Eigen::Index>(b)));
    body_weight_moment(model, s, ws.pose.kin, static_cast<int>(b), c + X.R.col(1), Q, shifted);
    basis.com_slope.col(static_cast<Eigen::Index>(b)) = shifted - basis.gravity.col(static_cast<Eigen::Index>(b));
  }
}

namespace {

// Variation v at a posture of basis B: the capacity of `muscles` (as muscle_capacity computes it,
// the same operations: a nominal variation gives the study's bits) and the required moments.
void apply_variation(const Model& model, const PostureBasis& B, const ModelVariation& v, const std::vector<int>& muscles,
                     MuscleCapacity& cap, Eigen::VectorXd& required) {
  const std::size_t nm = model.muscles.size();
  cap.max_active_force.resize(nm);
  cap.weight.resize(nm);
  cap.moment.resize(B.moment_arm.rows(), static_cast<Eigen::Index>(nm));
  for (int i : muscles) {
    const auto k = static_cast<std::size_t>(i);
    const double fmax = v.strength[k] * B.max_active[k];
    const double ratio = fmax / model.muscles[k].max_isometric_force;
    cap.max_active_force[k] = fmax;
    cap.weight[k] = 2.0 * ratio * ratio;
    for (Eigen::Index j = 0; j < B.moment_arm.rows(); ++j) cap.moment(j, i) = B.moment_arm(j, i) * fmax * v.arm_scale[k];
  }
  required = B.required;
  if (v.moves_gravity)
    for (std::size_t k = 1; k < v.mass_scale.size(); ++k)
      required -= (v.mass_scale[k] - 1.0) * B.gravity.col(static_cast<Eigen::Index>(k)) +
                  v.mass_scale[k] * v.com_shift[k] * B.com_slope.col(static_cast<Eigen::Index>(k));
}

// The hand load's moment at the nominal posture (per N down) and its change per m of the hand
// points' shift along each of their bodies' axes (dofs x 3).
struct NominalLoad {
  Eigen::VectorXd moment;
  Eigen::MatrixXd slope;
};

NominalLoad nominal_load(const Model& model, const SeatedSetup& s, SeatedWorkspace& ws) {
  NominalLoad out;
  Eigen::VectorXd Q;
  seated_hand_load_moment(model, s, ws.pose.kin, Q, out.moment);
  out.slope.resize(out.moment.size(), 3);
  for (int a = 0; a < 3; ++a) {
    SeatedSetup shifted = s;
    for (auto& h : shifted.hand_points) h.point += Vec3::Unit(a);
    Eigen::VectorXd m;
    seated_hand_load_moment(model, shifted, ws.pose.kin, Q, m);
    out.slope.col(a) = m - out.moment;
  }
  return out;
}

// Scratch of one thread's runs.
struct RunScratch {
  SeatedWorkspace ws;
  PostureSolution evaluated;
  std::vector<char> held;
  std::vector<int> muscles;  // the case's, in channel order
  explicit RunScratch(const Model& m) : ws(m) {}
};

// Case c under variation v at every posture: which are held, and the summary.
RobustnessSummary run_case(const Model& model, const Case& c, const std::vector<PostureBasis>& bases,
                           const RobustnessResult& shape, const NominalLoad& load, const ModelVariation& v, RunScratch& r) {
  r.held.assign(bases.size(), 0);
  r.muscles.clear();
  for (const Channel& ch : c.channels) r.muscles.insert(r.muscles.end(), ch.muscles.begin(), ch.muscles.end());
  RobustnessSummary out;
  for (std::size_t g = 0; g < bases.size(); ++g) {
    Eigen::VectorXd& b = r.evaluated.required_moment;
    apply_variation(model, bases[g], v, r.muscles, r.ws.capacity, b);
    r.evaluated.trunk_pitch = shape.pitch_deg[g / shape.roll_deg.size()] * kDeg;
    r.evaluated.trunk_roll = shape.roll_deg[g % shape.roll_deg.size()] * kDeg;
    r.held[g] = holds_evaluated_posture(c, r.evaluated, r.ws) ? 1 : 0;
    out.feasible_count += r.held[g];
    if (static_cast<long>(g) == shape.nominal_index && r.held[g]) {
      const Eigen::VectorXd gload = load.moment + load.slope * v.hand_shift;
      out.load_at_nominal = std::max(0.0, max_hand_load(r.ws.channel_qp.A, gload, b, r.ws.hand_load));
    }
  }
  out.feasible_percent_of_grid = 100.0 * out.feasible_count / static_cast<double>(bases.size());
  const RegionExtent e = feasible_region_extent(shape.pitch_deg, shape.roll_deg, shape.nominal_index,
                                                std::vector<bool>(r.held.begin(), r.held.end()));
  out.max_flexion_deg = e.max_flexion_deg;
  out.max_extension_deg = e.max_extension_deg;
  out.max_lateral_bend_deg = e.max_lateral_bend_deg;
  return out;
}

// Every process's samples and counts, summed (each process left zeros where it solved nothing: a
// sum with zeros is exact).
void sum_over_processes(const SampleShare& share, RobustnessCase& rc) {
  std::vector<double> pack(rc.held_count.begin(), rc.held_count.end());
  for (const RobustnessSummary& s : rc.samples)
    pack.insert(pack.end(), {static_cast<double>(s.feasible_count), s.feasible_percent_of_grid, s.max_flexion_deg,
                             s.max_extension_deg, s.max_lateral_bend_deg, s.load_at_nominal});
  share.sum(pack);
  std::size_t at = 0;
  for (int& n : rc.held_count) n = static_cast<int>(pack[at++]);
  for (RobustnessSummary& s : rc.samples) {
    s.feasible_count = static_cast<int>(pack[at++]);
    s.feasible_percent_of_grid = pack[at++];
    s.max_flexion_deg = pack[at++];
    s.max_extension_deg = pack[at++];
    s.max_lateral_bend_deg = pack[at++];
    s.load_at_nominal = pack[at++];
  }
}

// The nominal model with each (parameter, group) that value_of gives a value set to it.
template <class ValueOf>
ModelVariation vary(const std::vector<ResolvedParameter>& params, const ModelVariation& nominal, ValueOf value_of) {
  ModelVariation v = nominal;
  for (const ResolvedParameter& p : params)
    for (std::size_t g = 0; g < p.groups.size(); ++g)
      if (const std::optional<double> x = value_of(p, g)) set_group(p, g, *x, v);
  return v;
}

// Sample k's draws, in order: parameters, then their groups, from its own stream.
std::vector<double> sample_draws(const std::vector<ResolvedParameter>& params, std::uint64_t seed, long k) {
  SampleStream rng(seed, k);
  std::vector<double> d;
  for (const ResolvedParameter& p : params)
    for (std::size_t g = 0; g < p.groups.size(); ++g) d.push_back(draw(p.p, rng));
  return d;
}

ModelVariation variation_of_draws(const std::vector<ResolvedParameter>& params, const ModelVariation& nominal,
                                  const std::vector<double>& d) {
  std::size_t next = 0;
  return vary(params, nominal, [&](const ResolvedParameter&, std::size_t) { return std::optional<double>(d[next++]); });
}

// What every run of every case shares: the parameters, the postures' bases, the nominal load.
struct Sampling {
  const Model& model;
  const std::vector<ResolvedParameter>& params;
  const std::vector<PostureBasis>& bases;
  const NominalLoad& load;
  const RobustnessResult& res;
  ModelVariation nominal;
  template <class ValueOf>
  ModelVariation variation(ValueOf value_of) const {
    return vary(params, nominal, value_of);
  }
  RobustnessSummary run(const Case& c, const ModelVariation& v, RunScratch& r) const {
    return run_case(model, c, bases, res, load, v, r);
  }
};

// Every posture evaluated once (in parallel, into fixed slots), and the load's moment at nominal.
std::vector<PostureBasis> evaluate_postures(const Model& model, const SeatedSetup& s, const RobustnessResult& res, bool gravity,
                                            int threads, NominalLoad& load) {
  const std::size_t nr = res.roll_deg.size();
  const long postures = static_cast<long>(res.pitch_deg.size() * nr);
  std::vector<PostureBasis> bases(static_cast<std::size_t>(postures));
  ParallelError error;
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(threads, model);
  std::vector<PostureSolution> solutions(workspaces.size());
#pragma omp parallel num_threads(threads)
  {
    SeatedWorkspace& ws = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
    PostureSolution& sol = solutions[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 16)
    for (long g = 0; g < postures; ++g) try {
        evaluate_seated_posture(model, s, res.pitch_deg[static_cast<std::size_t>(g) / nr] * kDeg,
                                res.roll_deg[static_cast<std::size_t>(g) % nr] * kDeg, ws, sol);
        posture_basis(model, s, ws, sol, gravity, bases[static_cast<std::size_t>(g)]);
        if (g == res.nominal_index) load = nominal_load(model, s, ws);
      } catch (...) {
        error.record(g);
      }
  }
  error.rethrow();
  return bases;
}

// Case rc.c: nominal, worst case, tornado ends, then the samples (this process's share, in
// parallel into fixed slots), their counts and bands.
void sample_case(const Sampling& S, int threads, const SampleShare& share, RobustnessCase& rc,
                 const std::function<void(long, long)>& progress) {
  const RobustnessResult& res = S.res;
  const std::size_t postures = S.bases.size();
  rc.samples.resize(static_cast<std::size_t>(res.samples));
  rc.held_count.assign(postures, 0);
  RunScratch r(S.model);
  rc.nominal = S.run(rc.c, S.nominal, r);
  rc.nominal_held = r.held;
  const ModelVariation worst = S.variation([](const ResolvedParameter& p, std::size_t) -> std::optional<double> {
    if (p.p.kind == UncertainKind::Strength || p.p.kind == UncertainKind::MomentArm) return p.p.low;
    return std::nullopt;
  });
  rc.worst_case = S.run(rc.c, worst, r);
  rc.worst_held = r.held;
  for (const ResolvedParameter& alone : S.params)
    for (const bool high : {false, true}) {
      const ModelVariation v = S.variation([&](const ResolvedParameter& p, std::size_t) -> std::optional<double> {
        if (&p != &alone) return std::nullopt;
        return high ? p.p.high : p.p.low;
      });
      (high ? rc.high : rc.low).push_back(S.run(rc.c, v, r));
    }
  std::vector<std::vector<int>> counts(static_cast<std::size_t>(threads), std::vector<int>(postures, 0));
  std::vector<RunScratch> scratch = per_thread<RunScratch>(threads, S.model);
  std::atomic<long> run{0};
  ParallelError error;
#pragma omp parallel num_threads(threads)
  {
    RunScratch& mine = scratch[static_cast<std::size_t>(omp_get_thread_num())];
    std::vector<int>& count = counts[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 4)
    for (long k = 0; k < res.samples; ++k) try {
        if (k % share.count != share.index) continue;
        const ModelVariation v = variation_of_draws(S.params, S.nominal, rc.draws[static_cast<std::size_t>(k)]);
        rc.samples[static_cast<std::size_t>(k)] = S.run(rc.c, v, mine);
        for (std::size_t g = 0; g < postures; ++g) count[g] += mine.held[g];
        const long done = run.fetch_add(1) + 1;
        if (progress && omp_get_thread_num() == 0) progress(done, res.samples);  // one thread tells
      } catch (...) {
        error.record(k);
      }
  }
  error.rethrow();
  if (progress) progress(res.samples, res.samples);
  for (const auto& count : counts)
    for (std::size_t g = 0; g < count.size(); ++g) rc.held_count[g] += count[g];
  if (share.count > 1) sum_over_processes(share, rc);
  for (int m = 0; m < 5; ++m) {
    std::vector<double> values;
    for (const RobustnessSummary& x : rc.samples) values.push_back(summary_value(x, m));
    rc.bands[m] = percentile_band(values);
  }
  for (int n : rc.held_count) rc.robust_count += n >= res.probability * static_cast<double>(res.samples) ? 1 : 0;
}

}  // namespace

std::vector<int> robustness_cases(const StudySettings& study, const RobustnessSettings& settings,
                                  const std::vector<int>& case_ids) {
  if (!case_ids.empty()) return case_ids;
  return settings.cases.empty() ? study.excitation_map_cases : settings.cases;
}

RobustnessSize robustness_size(const Model& model, const StudyPlan& study_plan, const RobustnessSettings& settings,
                               const std::vector<int>& case_ids, long samples) {
  const StudySettings& study = study_plan.header.study;
  if (!settings.present) throw InputError(study.file + ": no [robustness] section");
  const std::vector<int> ids = robustness_cases(study, settings, case_ids);
  const StudyPlan plan = plan_subset(study_plan, ids);
  RobustnessSize z;
  z.samples = samples > 0 ? samples : settings.samples;
  z.postures = static_cast<long>(plan.header.pitch_deg.size() * plan.header.roll_deg.size());
  for (const CaseResult& planned : plan.header.cases) {
    if (std::find(ids.begin(), ids.end(), planned.c.id) == ids.end()) continue;
    long draws = 0;
    for (const ResolvedParameter& p : resolve_parameters(model, study, settings, &planned.c))
      draws += static_cast<long>(p.labels.size());
    z.draws_per_sample = std::max(z.draws_per_sample, draws);
    ++z.cases;
  }
  const double samples_d = static_cast<double>(z.samples), postures = static_cast<double>(z.postures);
  const double cases = static_cast<double>(z.cases), draws = static_cast<double>(z.draws_per_sample);
  // A sample of a case: its draws (a heap block) and its summary; when written, its samples.csv
  // line (about 18 characters a number) twice, the stream and its text.
  const double per_sample = 8.0 * draws + 40 + sizeof(RobustnessSummary) + 2 * 18.0 * (draws + 6);
  // A posture's basis: moment arms and gravity per DOF and muscle or body, and per case its counts.
  const double dofs = static_cast<double>(plan.setup.dofs.size()), muscles = static_cast<double>(model.muscles.size());
  const double bodies = static_cast<double>(model.bodies.size());
  const double per_posture = 8.0 * dofs * (muscles + 2 * bodies + 1) + 8.0 * muscles + 5 * 16.0 + cases * 6.0;
  // And drawing the figures: about 12 MB, measured.
  z.memory_bytes = cases * samples_d * per_sample + postures * per_posture + 12e6;
  z.disk_bytes = cases * (samples_d * 18.0 * (draws + 6) + postures * 40.0 + 0.5e6);
  return z;
}

RobustnessResult run_robustness(const Model& model, const StudyPlan& study_plan, const RobustnessSettings& settings,
                                const std::vector<int>& case_ids, int threads, long samples, const SampleShare& share,
                                const std::function<void(long, long)>& progress) {
  const StudySettings& study = study_plan.header.study;
  if (!settings.present) throw InputError(study.file + ": no [robustness] section");
  const std::vector<int> ids = robustness_cases(study, settings, case_ids);
  const StudyPlan plan = plan_subset(study_plan, ids);
  check_grid_inside_model(model, plan);
  RobustnessResult res;
  res.study = study;
  res.settings = settings;
  res.pitch_deg = plan.header.pitch_deg;
  res.roll_deg = plan.header.roll_deg;
  res.nominal_index = plan.header.nominal_index;
  res.samples = samples > 0 ? samples : settings.samples;
  res.seed = settings.seed;
  res.probability = settings.probability;
  bool gravity = false;
  for (const UncertainParameter& p : settings.parameters) {
    res.parameter_names.push_back(p.name);
    gravity |= p.kind == UncertainKind::Mass || p.kind == UncertainKind::MassCenterHeight;
  }
  std::vector<RobustnessCase> cases;
  std::vector<std::vector<ResolvedParameter>> params;  // per case: "per channel" draws are the case's
  for (const CaseResult& planned : plan.header.cases) {
    if (std::find(ids.begin(), ids.end(), planned.c.id) == ids.end()) continue;  // plan_subset adds case 1
    RobustnessCase rc;
    rc.c = planned.c;
    params.push_back(resolve_parameters(model, study, settings, &rc.c));  // before any solve: errors first
    for (const ResolvedParameter& p : params.back())
      rc.draw_labels.insert(rc.draw_labels.end(), p.labels.begin(), p.labels.end());
    for (long k = 0; k < res.samples; ++k) rc.draws.push_back(sample_draws(params.back(), res.seed, k));
    rc.worst_case_inexact_reason = worst_case_inexact_reason(params.back(), rc.c);
    rc.worst_case_exact = rc.worst_case_inexact_reason.empty();
    cases.push_back(std::move(rc));
  }
  if (threads <= 0) threads = omp_get_max_threads();
  NominalLoad load;
  const std::vector<PostureBasis> bases = evaluate_postures(model, plan.setup, res, gravity, threads, load);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const Sampling S{model, params[c], bases, load, res, nominal_variation(model, plan.setup)};
    const long before = static_cast<long>(c) * res.samples, total = static_cast<long>(cases.size()) * res.samples;
    std::function<void(long, long)> told;
    if (progress) told = [&](long done, long) { progress(before + done, total); };
    sample_case(S, threads, share, cases[c], told);
    res.cases.push_back(std::move(cases[c]));
  }
  return res;
}

struct PostureSampler::Variations {
  std::vector<ModelVariation> samples;
};

PostureSampler::PostureSampler(const Model& model, const StudyPlan& plan, const RobustnessSettings& settings, long samples)
    : model_(&model), samples_(samples) {
  const std::vector<ResolvedParameter> params = resolve_parameters(model, plan.header.study, settings, nullptr);
  auto v = std::make_shared<Variations>();
  const ModelVariation nominal = nominal_variation(model, plan.setup);
  for (long k = 0; k < samples; ++k)
    v->samples.push_back(variation_of_draws(params, nominal, sample_draws(params, settings.seed, k)));
  for (const ResolvedParameter& p : params)
    moves_gravity_ |= p.p.kind == UncertainKind::Mass || p.p.kind == UncertainKind::MassCenterHeight;
  for (std::size_t i = 0; i < model.muscles.size(); ++i) all_muscles_.push_back(static_cast<int>(i));
  variations_ = std::move(v);
}

void PostureSampler::apply(long k, const PostureBasis& B, SeatedWorkspace& ws, Eigen::VectorXd& required) const {
  apply_variation(*model_, B, variations_->samples[static_cast<std::size_t>(k)], all_muscles_, ws.capacity, required);
}

}  // namespace trunkfes
