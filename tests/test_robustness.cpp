// Robustness: Monte Carlo against the nominal study, against studies of
// models changed by hand (an independent path: the whole posture evaluated again), monotonicity in
// strength, thread invariance.
#include <gtest/gtest.h>

#include <cmath>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>

#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

StudyDefinition coarse_reference() {
  StudyDefinition study = read_study_file(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  study.pitch = {-24, 52, 4};
  study.roll = {0, 20, 4};
  return study;
}

UncertainParameter parameter(UncertainKind kind, double low, double high) {
  UncertainParameter p;
  p.name = kUncertainKindNames[static_cast<int>(kind)];
  p.kind = kind;
  p.low = low;
  p.high = high;
  return p;
}

TEST(Robustness, PercentilesInterpolateOrderStatistics) {
  std::vector<double> v;
  for (int i = 101; i >= 1; --i) v.push_back(i);
  v.push_back(NAN);
  const Band b = percentile_band(v);
  EXPECT_EQ(b.defined, 101);
  EXPECT_DOUBLE_EQ(b.p5, 6.0);
  EXPECT_DOUBLE_EQ(b.median, 51.0);
  EXPECT_DOUBLE_EQ(b.p95, 96.0);
  const Band two = percentile_band({1.0, 2.0});
  EXPECT_DOUBLE_EQ(two.p5, 1.05);
  EXPECT_DOUBLE_EQ(two.p95, 1.95);
  EXPECT_TRUE(std::isnan(percentile_band({NAN}).median));
}

TEST(Robustness, ZeroSpreadIsTheNominalStudy) {
  // Every parameter's range collapsed to its nominal value: each sample is the study, to the bit.
  StudyDefinition study = coarse_reference();
  auto& params = study.robustness.parameters;
  for (UncertainParameter& p : params) {
    const double nominal = p.kind == UncertainKind::Strength ? study.subject.stimulated_force_factor
                           : p.kind == UncertainKind::Mass || p.kind == UncertainKind::MomentArm ? 1.0
                                                                                                 : 0.0;
    p.low = p.high = p.mean = nominal;
  }
  params.back().distribution = Distribution::Normal;
  const Model model = read_osim_file(study.model_path);
  const RobustnessResult r = run_robustness(model, study, {8, 12}, 2, 12);
  const StudyResult plain = run_study(model, study, {8, 12}, 2);
  ASSERT_EQ(r.cases.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const RobustnessCase& rc = r.cases[c];
    const CaseResult& cr =
        *std::find_if(plain.cases.begin(), plain.cases.end(), [&](const CaseResult& x) { return x.c.id == rc.c.id; });
    for (std::size_t g = 0; g < cr.grid.size(); ++g) {
      EXPECT_EQ(rc.held_count[g], cr.grid[g].feasible ? 12 : 0) << "case " << cr.c.id << " posture " << g;
      EXPECT_EQ(rc.nominal_held[g] != 0, cr.grid[g].feasible);
    }
    for (const RobustnessSummary* s :
         {&rc.nominal, &rc.worst_case, &rc.samples.front(), &rc.samples.back(), &rc.low[0], &rc.high[4]}) {
      EXPECT_EQ(s->feasible_count, cr.feasible_count);
      EXPECT_EQ(s->load_at_nominal, cr.load_at_nominal);
      EXPECT_EQ(s->max_flexion_deg, cr.max_flexion_deg);
      EXPECT_EQ(s->max_extension_deg, cr.max_extension_deg);
      EXPECT_EQ(s->max_lateral_bend_deg, cr.max_lateral_bend_deg);
    }
    EXPECT_EQ(rc.bands[4].p5, cr.load_at_nominal);
    EXPECT_EQ(rc.bands[4].p95, cr.load_at_nominal);
    EXPECT_EQ(rc.robust_count, cr.feasible_count);
  }
}

// The study of `model` (changed by hand) for case `id`: what robustness must give.
CaseResult study_of(const Model& model, const StudyDefinition& study, int id) {
  const StudyResult r = run_study(model, study, {id}, 2);
  return *std::find_if(r.cases.begin(), r.cases.end(), [&](const CaseResult& x) { return x.c.id == id; });
}

TEST(Robustness, EachKindMatchesTheModelChangedByHand) {
  // One parameter at a time, fixed at one value (low = high), against the study of a model or
  // subject changed that way and evaluated from scratch.
  StudyDefinition base = coarse_reference();
  const Model model = read_osim_file(base.model_path);
  struct Kind {
    UncertainParameter p;
    std::function<void(Model&, StudyDefinition&)> change;
  };
  std::vector<Kind> kinds;
  kinds.push_back({parameter(UncertainKind::Strength, 0.4, 0.4),
                   [](Model&, StudyDefinition& s) { s.subject.stimulated_force_factor = 0.4; }});
  kinds.push_back({parameter(UncertainKind::Mass, 1.15, 1.15), [](Model& m, StudyDefinition&) {
                     for (Body& b : m.bodies) b.mass *= 1.15;
                   }});
  UncertainParameter com = parameter(UncertainKind::MassCenterHeight, 0.04, 0.04);
  com.bodies = {"thorax"};
  kinds.push_back({com, [](Model& m, StudyDefinition&) {
                     for (Body& b : m.bodies)
                       if (b.name == "thorax") b.mass_center.y() += 0.04;
                   }});
  // Moment arms x 1.2 hold what 1.2 x the strength holds (the channel moments are the same).
  kinds.push_back({parameter(UncertainKind::MomentArm, 1.2, 1.2),
                   [](Model&, StudyDefinition& s) { s.subject.stimulated_force_factor = 0.6; }});
  for (const Kind& k : kinds) {
    StudyDefinition study = base;
    study.robustness.parameters = {k.p};
    const RobustnessResult r = run_robustness(model, study, {8}, 2, 3);
    Model changed = model;
    StudyDefinition changed_study = base;
    k.change(changed, changed_study);
    const CaseResult expected = study_of(changed, changed_study, 8);
    const RobustnessCase& rc = r.cases[0];
    int differ = 0;
    for (std::size_t g = 0; g < expected.grid.size(); ++g) differ += (rc.held_count[g] == 3) != expected.grid[g].feasible;
    EXPECT_EQ(differ, 0) << k.p.name;
    EXPECT_EQ(rc.samples[1].feasible_count, expected.feasible_count) << k.p.name;
    EXPECT_NEAR(rc.samples[2].load_at_nominal, expected.load_at_nominal, 1e-7 * expected.load_at_nominal) << k.p.name;
    EXPECT_NE(rc.samples[0].feasible_count, rc.nominal.feasible_count) << k.p.name << " changes something";
  }
}

TEST(Robustness, HeldPosturesGrowWithStrength) {
  // Strength drawn per segment in [0.26, 0.5] for a case whose channels are single segments (case
  // 1: each of the 18 segments its own channel) and moment arms per segment in [0.9, 1]: every sample holds at least the
  // worst case (all at their lower bounds) and at most the nominal model; the worst case is the
  // study at 0.9 x 0.26.
  StudyDefinition study = coarse_reference();
  UncertainParameter p = parameter(UncertainKind::Strength, 0.26, 0.5);
  p.per = DrawPer::Segment;
  UncertainParameter arm = parameter(UncertainKind::MomentArm, 0.9, 1.0);
  arm.per = DrawPer::Segment;
  study.robustness.parameters = {p, arm};
  const Model model = read_osim_file(study.model_path);
  const RobustnessResult r = run_robustness(model, study, {1}, 2, 40);
  const RobustnessCase& rc = r.cases[0];
  EXPECT_TRUE(rc.worst_case_exact);
  for (std::size_t g = 0; g < rc.held_count.size(); ++g) {
    if (rc.worst_held[g]) {
      EXPECT_EQ(rc.held_count[g], 40);
    }
    if (!rc.nominal_held[g]) {
      EXPECT_EQ(rc.held_count[g], 0);
    }
  }
  for (const RobustnessSummary& s : rc.samples) {
    EXPECT_GE(s.feasible_count, rc.worst_case.feasible_count);
    EXPECT_LE(s.feasible_count, rc.nominal.feasible_count);
    EXPECT_GE(s.load_at_nominal, rc.worst_case.load_at_nominal - 1e-9);
    EXPECT_LE(s.load_at_nominal, rc.nominal.load_at_nominal + 1e-9);
  }
  EXPECT_LT(rc.worst_case.feasible_count, rc.nominal.feasible_count);
  EXPECT_LT(rc.bands[0].p5, rc.bands[0].p95);  // the samples spread
  StudyDefinition weak = study;
  weak.subject.stimulated_force_factor = 0.9 * 0.26;
  const CaseResult at_low = study_of(model, weak, 1);
  for (std::size_t g = 0; g < at_low.grid.size(); ++g) EXPECT_EQ(rc.worst_held[g] != 0, at_low.grid[g].feasible);
  // The tornado's high ends are the nominal model.
  EXPECT_EQ(rc.high[0].feasible_count, rc.nominal.feasible_count);
  EXPECT_EQ(rc.high[1].feasible_count, rc.nominal.feasible_count);
  EXPECT_LE(rc.low[0].feasible_count, rc.nominal.feasible_count);
  // Per muscle, case 8's tied channels (G1+G2+G3, ...) turn as well as scale: not exact, and the
  // reason names the parameter and the channel. A mass drawn beside them: the reason is the mass.
  study.robustness.parameters[0].per = DrawPer::Each;
  const RobustnessCase apart = run_robustness(model, study, {8}, 2, 2).cases[0];
  EXPECT_FALSE(apart.worst_case_exact);
  EXPECT_EQ(
      apart.worst_case_inexact_reason.rfind("'" + study.robustness.parameters[0].name + "' draws the muscles of channel ", 0), 0u)
      << apart.worst_case_inexact_reason;
  StudyDefinition massed = study;
  massed.robustness.parameters[0].per = DrawPer::Channel;
  UncertainParameter mass = parameter(UncertainKind::Mass, 0.9, 1.1);
  mass.name = "trunk mass";
  massed.robustness.parameters.insert(massed.robustness.parameters.begin(), mass);
  const RobustnessCase heavy = run_robustness(model, massed, {8}, 2, 2).cases[0];
  EXPECT_FALSE(heavy.worst_case_exact);
  EXPECT_EQ(heavy.worst_case_inexact_reason.rfind("'trunk mass' varies more than strengths and moment arms", 0), 0u)
      << heavy.worst_case_inexact_reason;
  // Per channel of the case: each channel one draw, exact again; and the worst case bounds the
  // samples (as above, now for tied channels).
  study.robustness.parameters[0].per = DrawPer::Channel;
  study.robustness.parameters[1].per = DrawPer::Channel;
  const RobustnessResult per_channel = run_robustness(model, study, {8}, 2, 30);
  const RobustnessCase& c8 = per_channel.cases[0];
  EXPECT_TRUE(c8.worst_case_exact);
  EXPECT_TRUE(c8.worst_case_inexact_reason.empty());
  EXPECT_EQ(c8.draw_labels.size(), 16u);  // 8 channels (4 a side), two parameters
  EXPECT_EQ(c8.draw_labels.front(), "strength:ES_r");
  for (std::size_t g = 0; g < c8.held_count.size(); ++g)
    if (c8.worst_held[g]) {
      EXPECT_EQ(c8.held_count[g], 30);
    }
  for (const RobustnessSummary& s : c8.samples) EXPECT_GE(s.feasible_count, c8.worst_case.feasible_count);
  study.robustness.parameters[0].per = DrawPer::All;
  study.robustness.parameters[1].per = DrawPer::All;
  EXPECT_TRUE(run_robustness(model, study, {8}, 2, 2).cases[0].worst_case_exact);
  // A search without a case cannot draw per channel.
  study.robustness.parameters[0].per = DrawPer::Channel;
  EXPECT_THROW(sampler_of(model, study, 2), InputError);
}

TEST(Robustness, SameResultsForAnyThreadCountAndSeedMatters) {
  StudyDefinition study = coarse_reference();
  const Model model = read_osim_file(study.model_path);
  const RobustnessResult one = run_robustness(model, study, {8}, 1, 16);
  const RobustnessResult three = run_robustness(model, study, {8}, 3, 16);
  EXPECT_EQ(one.cases[0].draws, three.cases[0].draws);
  EXPECT_EQ(one.cases[0].held_count, three.cases[0].held_count);
  for (std::size_t k = 0; k < 16; ++k) {
    EXPECT_EQ(one.cases[0].samples[k].feasible_count, three.cases[0].samples[k].feasible_count);
    EXPECT_EQ(one.cases[0].samples[k].load_at_nominal, three.cases[0].samples[k].load_at_nominal);
  }
  // Uniform draws inside each range; another seed, other draws.
  ASSERT_EQ(one.cases[0].draws[0].size(), one.cases[0].draw_labels.size());
  study.robustness.seed += 1;
  const RobustnessResult other = run_robustness(model, study, {8}, 2, 16);
  EXPECT_NE(other.cases[0].draws, one.cases[0].draws);
}

TEST(Robustness, ErrorsNameTheParameter) {
  StudyDefinition study = coarse_reference();
  const Model model = read_osim_file(study.model_path);
  UncertainParameter p = parameter(UncertainKind::Mass, 0.9, 1.1);
  p.bodies = {"spine"};
  study.robustness.parameters = {p};
  try {
    run_robustness(model, study, {8}, 1, 2);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robustness.parameter 1 (mass): the model has no body 'spine'"), std::string::npos)
        << e.what();
  }
  study.robustness.parameters = {parameter(UncertainKind::Strength, 0.3, 0.5), parameter(UncertainKind::Strength, 0.2, 0.4)};
  try {
    run_robustness(model, study, {8}, 1, 2);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robustness.parameter 2 (strength): muscle "), std::string::npos) << e.what();
  }
  // An empty case list would silently mean the default cases: refused, naming the key.
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  const auto at = text.find("cases = [8]", text.find("[robustness]"));
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "cases = []");
  try {
    read_study_string(text, "empty_cases.toml");
    FAIL() << "no error";
  } catch (const StudyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("robustness.cases: an empty list: leave the key out"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trunkfes
