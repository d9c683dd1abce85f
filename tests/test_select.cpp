// trunkfes select: the search against brute force (every set solved at every
// posture), the reference cases' scores against the study's, determinism, and [select] errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/study_file.hpp>
#include <trunkfes/setup/study_run.hpp>
#include "study_file_runs.hpp"
#include "test_support.hpp"

namespace trunkfes {
namespace {

StudyDefinition reference_with(const std::string& extra, const std::string& grid) {
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  const auto at = text.find("[grid]");
  const auto end = text.find("[outputs]");
  text = text.substr(0, at) + grid + "\n" + text.substr(end);
  text = text.substr(0, text.find("[select]")) + extra;  // the reference's own [select] replaced
  return read_study_string(text, std::string(TRUNKFES_SOURCE_DIR) + "/studies/select_test.toml");
}

const Model& model() {
  static const Model m = read_osim_file(std::string(TRUNKFES_SOURCE_DIR) + "/models/seated_trunk_hip.osim");
  return m;
}

const char* kCoarseGrid = "[grid]\npitch_deg = { from = -25, to = 55, step = 5 }\nroll_deg = { from = 0, to = 20, step = 5 }\n";

// Every admissible set solved at every posture, ranked the same way: the search's verdicts, scores
// and ranking are identical, and every verdict is accounted for by the proof.
TEST(Select, MatchesBruteForceOnASmallInstance) {
  const StudyDefinition study = reference_with(
      "[select]\ncandidates = [[\"ES\"], [\"EO\", \"IO\"], [\"EO\"], [\"G1\", \"G2\", \"G3\"], [\"G2\"], [\"IL\", \"PM\"], "
      "[\"PM\"], "
      "[\"QL\"], [\"LD1\", \"LD2\"]]\nchannels_per_side = \"2..4\"\nobjective = { lexicographic = [\"feasible\", "
      "\"load_at_nominal\"] }\n",
      kCoarseGrid);
  const SelectResult r = run_select(model(), study, 2);
  const SelectProof& p = r.proof;
  EXPECT_EQ(p.solved + p.by_subset + p.by_relaxation, p.verdicts);
  EXPECT_GT(p.by_subset, 0);
  EXPECT_GT(p.by_relaxation, 0);
  // Brute force: the sets in candidate order, each a case solved at every posture.
  const StudyPlan plan = plan_study(model(), study, {1});
  const auto& h = plan.header;
  std::vector<std::vector<int>> all;
  const int n = static_cast<int>(r.candidates.size());
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> s;
    for (int j = 0; j < n; ++j)
      if (mask & (1 << j)) s.push_back(j);
    if (s.size() < 2 || s.size() > 4) continue;
    std::set<std::string> segs;
    bool overlap = false;
    for (int j : s)
      for (const auto& seg : r.candidates[static_cast<std::size_t>(j)]) overlap |= !segs.insert(seg).second;
    if (!overlap) all.push_back(s);
  }
  std::sort(all.begin(), all.end());  // lexicographic: the search's order
  ASSERT_EQ(all.size(), r.ranking.size());
  SeatedWorkspace ws(model());
  std::vector<std::pair<std::vector<double>, std::vector<int>>> brute;
  std::map<std::vector<int>, const ChannelSet*> found;
  for (const auto& s : r.ranking) found[s.candidates] = &s;
  const double case1 = r.case1_feasible_count;
  for (const auto& s : all) {
    CaseDefinition def;
    for (int j : s) def.channels.push_back(r.candidates[static_cast<std::size_t>(j)]);
    const Case c = build_case(model(), study, def);
    ASSERT_TRUE(found.count(s));
    const ChannelSet& got = *found[s];
    int count = 0;
    for (std::size_t g = 0; g < h.pitch_deg.size() * h.roll_deg.size(); ++g) {
      const PostureSolution sol = solve_posture(model(), plan.setup, c, h.pitch_deg[g / h.roll_deg.size()] * kDeg,
                                                h.roll_deg[g % h.roll_deg.size()] * kDeg, ws, HandLoad::Skip);
      ASSERT_EQ(r.holds(got, g), sol.feasible) << got.label << " at grid index " << g;
      count += sol.feasible;
    }
    const double load = solve_posture(model(), plan.setup, c, 0.0, 0.0, ws).max_load;
    EXPECT_EQ(got.feasible_count, count);
    const bool nominal = r.holds(got, static_cast<std::size_t>(h.nominal_index));
    EXPECT_EQ(got.load_at_nominal, nominal ? load : 0.0) << got.label;
    brute.push_back({{100.0 * count / case1, nominal ? load : 0.0}, s});
  }
  // The Pareto front: no set dominates a member; every other set is dominated by one.
  auto dominates = [](const ChannelSet& a, const ChannelSet& b) {
    const double fa = std::isnan(a.extent.max_flexion_deg) ? 0 : a.extent.max_flexion_deg;
    const double fb = std::isnan(b.extent.max_flexion_deg) ? 0 : b.extent.max_flexion_deg;
    const bool ge =
        a.feasible_percent_of_case1 >= b.feasible_percent_of_case1 && a.load_at_nominal >= b.load_at_nominal && fa >= fb;
    const bool gt = a.feasible_percent_of_case1 > b.feasible_percent_of_case1 || a.load_at_nominal > b.load_at_nominal || fa > fb;
    return ge && gt;
  };
  ASSERT_FALSE(r.pareto_front.empty());
  std::vector<bool> on(r.ranking.size(), false);
  for (int i : r.pareto_front) on[static_cast<std::size_t>(i)] = true;
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    bool dominated = false;
    for (const auto& other : r.ranking) dominated |= dominates(other, r.ranking[i]);
    EXPECT_EQ(on[i], !dominated) << r.ranking[i].label;
  }
  std::stable_sort(brute.begin(), brute.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < brute.size(); ++i) {
    EXPECT_EQ(r.ranking[i].candidates, brute[i].second) << "rank " << i + 1;
    EXPECT_EQ(r.ranking[i].objective, brute[i].first) << "rank " << i + 1;
  }
}

// The reference study's 4-channel cases, found among the sets, score what `study` gives them;
// the results are the same for 1 and 3 threads.
TEST(Select, ReferenceCasesScoreAsInTheStudy) {
  const StudyDefinition study = reference_with("[select]\nchannels_per_side = 4\n", kCoarseGrid);
  const SelectResult r1 = run_select(model(), study, 1);
  const SelectResult r3 = run_select(model(), study, 3);
  ASSERT_EQ(r1.ranking.size(), r3.ranking.size());
  for (std::size_t i = 0; i < r1.ranking.size(); ++i) {
    EXPECT_EQ(r1.ranking[i].candidates, r3.ranking[i].candidates);
    EXPECT_EQ(r1.ranking[i].search_index, r3.ranking[i].search_index);
    EXPECT_EQ(r1.ranking[i].load_at_nominal, r3.ranking[i].load_at_nominal);
  }
  EXPECT_EQ(r1.verdicts.words, r3.verdicts.words);
  EXPECT_EQ(r1.proof.solved, r3.proof.solved);
  EXPECT_EQ(r1.proof.by_relaxation, r3.proof.by_relaxation);
  const StudyResult s = run_study(model(), study, {}, 2);
  int matched = 0;
  for (const auto& set : r1.ranking) {
    if (set.reference_case == 0) continue;
    ++matched;
    const auto c =
        std::find_if(s.cases.begin(), s.cases.end(), [&](const CaseResult& x) { return x.c.id == set.reference_case; });
    ASSERT_NE(c, s.cases.end());
    EXPECT_EQ(set.feasible_count, c->feasible_count) << set.reference_case;
    EXPECT_EQ(set.feasible_percent_of_case1, c->feasible_percent_of_case1) << set.reference_case;
    EXPECT_EQ(set.load_at_nominal, c->nominal_feasible ? c->load_at_nominal : 0.0) << set.reference_case;
    if (c->nominal_feasible) {
      EXPECT_EQ(set.extent.max_flexion_deg, c->max_flexion_deg) << set.reference_case;
      EXPECT_EQ(set.extent.max_lateral_bend_deg, c->max_lateral_bend_deg) << set.reference_case;
    }
  }
  EXPECT_EQ(matched, 17);  // cases 6-22 have four channels a side
  EXPECT_EQ(r1.case1_feasible_count, s.cases.front().feasible_count);
  // The other 12 are outside the search, scored as `study` gives them, each placed where its
  // objective falls among the ranked sets.
  ASSERT_EQ(r1.outside_cases.size(), 12u);
  for (const auto& o : r1.outside_cases) {
    const auto c = std::find_if(s.cases.begin(), s.cases.end(), [&](const CaseResult& x) { return x.c.id == o.id; });
    ASSERT_NE(c, s.cases.end());
    EXPECT_NE(o.scores.channels_per_side, 4) << o.id;
    EXPECT_EQ(o.scores.feasible_count, c->feasible_count) << o.id;
    EXPECT_EQ(o.scores.load_at_nominal, c->nominal_feasible ? c->load_at_nominal : 0.0) << o.id;
    const auto rank = static_cast<std::size_t>(o.rank_if_admitted);
    ASSERT_GE(rank, 1u);
    ASSERT_LE(rank, r1.ranking.size() + 1);
    if (rank > 1) {
      EXPECT_GT(r1.ranking[rank - 2].objective, o.scores.objective) << o.id;
    }
    if (rank <= r1.ranking.size()) {
      EXPECT_LE(r1.ranking[rank - 1].objective, o.scores.objective) << o.id;
    }
  }
}

// Split over processes (PostureShare): each of three shares walks its postures only; their
// verdicts and counts, combined as MPI_Allreduce would (maximum, sum), are the one-process run's.
TEST(Select, SharesOfThePosturesCombineToTheWholeRun) {
  const StudyDefinition study = reference_with(
      "[select]\ncandidates = [[\"ES\"], [\"EO\", \"IO\"], [\"G1\", \"G2\", \"G3\"], [\"IL\", \"PM\"], [\"QL\"], "
      "[\"RA\"]]\nchannels_per_side = \"2..3\"\n",
      kCoarseGrid);
  const SelectResult whole = run_select(model(), study, 2);
  std::vector<std::uint64_t> verdicts;
  std::vector<long> counts(6, 0);
  for (int i = 0; i < 3; ++i) {
    PostureShare share;
    share.index = i;
    share.count = 3;
    share.merge = [&](std::vector<std::uint64_t>& v, std::vector<long>& c) {
      if (verdicts.empty()) verdicts.assign(v.size(), 0);
      for (std::size_t k = 0; k < v.size(); ++k) verdicts[k] |= v[k];
      for (std::size_t k = 0; k < c.size(); ++k) counts[k] += c[k];
    };
    run_select(model(), study, 1, share);
  }
  // The sets' words, then case 1's bits by posture.
  std::vector<std::uint64_t> expected = whole.verdicts.words;
  const std::size_t postures = whole.case1_feasible.size();
  expected.resize(expected.size() + (postures + 63) / 64, 0);
  for (std::size_t g = 0; g < postures; ++g)
    if (whole.case1_feasible[g]) expected[whole.verdicts.words.size() + g / 64] |= std::uint64_t{1} << (g % 64);
  EXPECT_EQ(verdicts, expected);
  EXPECT_EQ(counts, (std::vector<long>{whole.proof.own_qps, whole.proof.relaxation_qps, whole.proof.solved, whole.proof.by_subset,
                                       whole.proof.by_relaxation, whole.robust_qps}));
  PostureShare bad;
  bad.index = 3;
  bad.count = 3;
  EXPECT_THROW(run_select(model(), study, 1, bad), InputError);
}

// [select] robust_samples: each set's robust score is the robustness command's for the same
// channels (its samples are the same, each sample's verdicts found by the search's walk), for the
// sets that are study cases and for the cases outside the search; every set holds robustly at most
// what it holds in every sample... and with no spread, robust is nominal.
TEST(Select, RobustScoreIsTheRobustnessOfTheSameChannels) {
  StudyDefinition study =
      reference_with("[select]\nchannels_per_side = 4\nrobust_samples = 4\nobjective = \"robust_feasible\"\n", kCoarseGrid);
  ASSERT_EQ(study.select.robust_samples, 4);
  const SelectResult r = run_select(model(), study, 2);
  EXPECT_GT(r.robust_qps, 0);
  std::vector<int> ids;
  for (const auto& set : r.ranking)
    if (set.reference_case) ids.push_back(set.reference_case);
  ASSERT_EQ(ids.size(), 17u);
  const RobustnessResult rob = run_robustness(model(), study, ids, 2, 4);
  for (const auto& set : r.ranking) {
    ASSERT_GE(set.robust_count, 0);
    EXPECT_EQ(set.objective.front(), set.robust_percent_of_case1);
    if (!set.reference_case) continue;
    const auto c =
        std::find_if(rob.cases.begin(), rob.cases.end(), [&](const RobustnessCase& x) { return x.c.id == set.reference_case; });
    ASSERT_NE(c, rob.cases.end());
    EXPECT_EQ(set.robust_count, c->robust_count) << set.reference_case;
  }
  for (const auto& o : r.outside_cases) {
    const RobustnessResult one = run_robustness(model(), study, {o.id}, 2, 4);
    EXPECT_EQ(o.scores.robust_count, one.cases[0].robust_count) << o.id;
  }
  // Ranked by it: best first.
  for (std::size_t i = 1; i < r.ranking.size(); ++i)
    EXPECT_GE(r.ranking[i - 1].robust_percent_of_case1, r.ranking[i].robust_percent_of_case1);
  // No spread: robust is nominal, set for set.
  for (UncertainParameter& p : study.robustness.parameters) {
    const double nominal = p.kind == UncertainKind::Strength ? study.subject.stimulated_force_factor
                           : p.kind == UncertainKind::Mass || p.kind == UncertainKind::MomentArm ? 1.0
                                                                                                 : 0.0;
    p.low = p.high = nominal;
  }
  const SelectResult flat = run_select(model(), study, 2);
  for (const auto& set : flat.ranking) EXPECT_EQ(set.robust_count, set.feasible_count) << set.label;
  // Needs [robustness]; the objective needs the samples.
  std::string text = test::read_text(std::string(TRUNKFES_SOURCE_DIR) + "/studies/reference.toml");
  std::string no_samples = text;
  no_samples.replace(no_samples.find("objective = \"feasible\""), 22, "objective = \"robust_feasible\"");
  try {
    read_study_string(no_samples, "x.toml");
    ADD_FAILURE() << "no error";
  } catch (const StudyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("select.objective: robust_feasible needs select.robust_samples > 0"), std::string::npos)
        << e.what();
  }
  std::string no_robustness = text;
  no_robustness.erase(no_robustness.find("[robustness]"), no_robustness.find("[segments]") - no_robustness.find("[robustness]"));
  no_robustness.replace(no_robustness.find("top = 20"), 8, "top = 20\nrobust_samples = 5");
  try {
    read_study_string(no_robustness, "x.toml");
    ADD_FAILURE() << "no error";
  } catch (const StudyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("select.robust_samples: needs a [robustness] section"), std::string::npos) << e.what();
  }
}

const char* kTwoSidedGrid =
    "[grid]\npitch_deg = { from = -25, to = 55, step = 5 }\nroll_deg = { from = -20, to = 20, step = 10 }\n";

// symmetric = false: each side its own channels. Every (right, left) pair of one-side sets solved
// at every posture of a two-sided grid gives the search's verdicts; the model being symmetric, a
// set's verdict at roll r is its mirror's (sides swapped) at -r, and a set with the same channels
// on both sides has the verdicts the symmetric search gives it.
TEST(Select, AsymmetricSetsMatchBruteForceAndMirror) {
  const std::string select =
      "[select]\ncandidates = [[\"ES\"], [\"EO\", \"IO\"], [\"IL\", \"PM\"], [\"QL\"], [\"G1\", \"G2\", "
      "\"G3\"]]\nrequired = [[\"ES\"]]\nchannels_per_side = \"2..3\"\n";
  const StudyDefinition study = reference_with(select + "symmetric = false\n", kTwoSidedGrid);
  const SelectResult r = run_select(model(), study, 2);
  const SelectResult sym = run_select(model(), reference_with(select, kTwoSidedGrid), 2);
  EXPECT_EQ(r.proof.solved + r.proof.by_subset + r.proof.by_relaxation, r.proof.verdicts);
  // One side's sets: ES and one or two more of the other four, no segment twice (none share one).
  std::vector<std::vector<int>> side_sets;
  for (int mask = 1; mask < 16; ++mask) {
    std::vector<int> s = {0};
    for (int j = 0; j < 4; ++j)
      if (mask & (1 << j)) s.push_back(j + 1);
    if (s.size() <= 3) side_sets.push_back(s);
  }
  ASSERT_EQ(side_sets.size(), 10u);
  ASSERT_EQ(r.ranking.size(), 100u);
  ASSERT_EQ(sym.ranking.size(), 10u);
  std::map<std::pair<std::vector<int>, std::vector<int>>, const ChannelSet*> found;
  for (const auto& s : r.ranking) {
    std::vector<int> right, left;
    for (std::size_t i = 0; i < s.candidates.size(); ++i) (s.sides[i] == 0 ? right : left).push_back(s.candidates[i]);
    found[{right, left}] = &s;
  }
  std::map<std::vector<int>, const ChannelSet*> symmetric;
  for (const auto& s : sym.ranking) symmetric[s.candidates] = &s;
  const StudyPlan plan = plan_study(model(), study, {1});
  const auto& h = plan.header;
  const std::size_t nr = h.roll_deg.size(), postures = h.pitch_deg.size() * nr;
  SeatedWorkspace ws(model());
  for (const auto& right : side_sets)
    for (const auto& left : side_sets) {
      Case c;
      for (const auto& [side, list] : {std::pair{std::string("r"), right}, std::pair{std::string("l"), left}}) {
        StudyDefinition one = study;
        one.sides = {side};
        CaseDefinition def;
        for (int j : list) def.channels.push_back(r.candidates[static_cast<std::size_t>(j)]);
        const Case part = build_case(model(), one, def);
        c.channels.insert(c.channels.end(), part.channels.begin(), part.channels.end());
      }
      ASSERT_TRUE(found.count({right, left}));
      const ChannelSet& got = *found[{right, left}];
      const ChannelSet& mirror = *found[{left, right}];
      for (std::size_t g = 0; g < postures; ++g) {
        const PostureSolution sol =
            solve_posture(model(), plan.setup, c, h.pitch_deg[g / nr] * kDeg, h.roll_deg[g % nr] * kDeg, ws, HandLoad::Skip);
        ASSERT_EQ(r.holds(got, g), sol.feasible) << got.label << " at grid index " << g;
        EXPECT_EQ(r.holds(got, g), r.holds(mirror, g / nr * nr + (nr - 1 - g % nr))) << got.label << " mirrored, at " << g;
        if (right == left) {
          EXPECT_EQ(r.holds(got, g), sym.holds(*symmetric.at(right), g)) << got.label << " at " << g;
        }
      }
      EXPECT_EQ(got.feasible_count, mirror.feasible_count);
      // (the LP's channels in another order: the same load to rounding)
      EXPECT_NEAR(got.load_at_nominal, mirror.load_at_nominal, 1e-9 * std::max(1.0, mirror.load_at_nominal));
      if (right == left) {
        EXPECT_EQ(got.reference_case, symmetric.at(right)->reference_case) << got.label;
        EXPECT_EQ(got.load_at_nominal, symmetric.at(right)->load_at_nominal) << got.label;
      } else {
        EXPECT_EQ(got.reference_case, 0);
        EXPECT_NE(got.label.find("r: "), std::string::npos) << got.label;
        EXPECT_NE(got.label.find("; l: "), std::string::npos) << got.label;
      }
    }
}

TEST(Select, StudyFileErrorsNameTheKey) {
  const std::pair<const char*, const char*> bad[] = {
      {"[select]\ncandidates = [[\"XX\"]]\n", "select.candidates: unknown segment 'XX'"},
      {"[select]\nchannels_per_side = \"4..2\"\n", "select.channels_per_side: needs 1 <= A <= B <= 64"},
      {"[select]\nchannels_per_side = \"four\"\n", "select.channels_per_side: expected N or \"A..B\""},
      {"[select]\nobjective = \"speed\"\n", "unknown score 'speed'"},
      {"[select]\nobjective = { weights = { feasible = -1 } }\n", "a weight is a number from 0 to 1e12"},
      {"[select]\ntop = 0\n", "select.top"},
      {"[select]\nbogus = 1\n", "bogus"},
      // Lists and settings that would do nothing are refused, not read as the default.
      {"[select]\ncandidates = []\n", "select.candidates: an empty list: leave the key out for the default"},
      {"[select]\nobjective = { weights = { feasible = 0, flexion = 0 } }\n", "every weight is 0"},
      {"[select]\ncandidates = [[\"ES\", \"ES\"]]\n", "select.candidates: segment 'ES' is twice in one channel"},
  };
  for (const auto& [text, message] : bad) {
    try {
      reference_with(text, kCoarseGrid);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("select_test.toml"), std::string::npos) << e.what();
    }
  }
  // A search with nothing admissible, or required channels that overlap, is refused.
  for (const auto& [text, message] :
       {std::pair{"[select]\ncandidates = [[\"ES\"], [\"QL\"]]\nchannels_per_side = 3\n", "no admissible set"},
        std::pair{"[select]\nrequired = [[\"EO\", \"IO\"], [\"EO\"]]\n", "share a segment"},
        std::pair{"[select]\nsymmetric = false\nchannels_per_side = 2\n",
                  "needs a roll grid over both sides (roll 5 deg has no -5)"},
        std::pair{"[select]\nsymmetric = false\n", "more than 1000000 partial sets"}}) {
    try {  // (the last on a grid over both sides: the reference's 25 candidates, 4 a side, on each side)
      run_select(model(),
                 reference_with(text, std::string(text).find("channels") == std::string::npos ? kTwoSidedGrid : kCoarseGrid), 1);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// A study file's run planned once (plan_study_run) gives what each analysis gives when planned and
// run alone: the grid's summaries, the search's ranking and placed cases, the Monte Carlo.
TEST(StudyRun, OnePlanGivesWhatEachAnalysisGivesAlone) {
  StudyDefinition study = read_study_file(std::string(TRUNKFES_TEST_DATA) + "/select_coarse.toml");
  study.robustness.samples = 5;
  study.select.candidates = {{"ES"}, {"EO", "IO"}, {"G1", "G2", "G3"}, {"IL", "PM"}, {"QL"}};
  study.select.min_per_side = 2;
  study.select.max_per_side = 3;
  study.select.robust_samples = 2;
  StudyRequest request;
  request.case_ids = {1, 8};
  request.select = true;
  request.robustness = true;
  request.threads = 2;
  const StudyRunPlan plan = plan_study_run(model(), study, request);
  ASSERT_EQ(plan.all.header.cases.size(), study.cases.size());  // the search places every case
  ASSERT_EQ(plan.grid.header.cases.size(), 2u);
  EXPECT_EQ(plan.grid.header.cases[1].c.id, 8);
  long postures = 0;
  const StudyRun run = run_study_file(model(), study, plan, request, [&](long, std::vector<std::vector<PostureSolution>>& block) {
    postures += static_cast<long>(block.front().size());
  });
  EXPECT_EQ(postures, static_cast<long>(run.result.pitch_deg.size() * run.result.roll_deg.size()));
  const StudyResult alone = run_study_summaries(model(), study, {1, 8}, 2);
  ASSERT_EQ(run.result.cases.size(), alone.cases.size());
  for (std::size_t c = 0; c < alone.cases.size(); ++c) {
    EXPECT_EQ(run.result.cases[c].feasible_count, alone.cases[c].feasible_count);
    EXPECT_EQ(run.result.cases[c].load_at_nominal, alone.cases[c].load_at_nominal);
  }
  ASSERT_TRUE(run.selection && run.robustness);
  EXPECT_FALSE(run.criteria || run.hand_force);  // the study asks for neither
  const SelectResult select_alone = run_select(model(), study, 2);
  ASSERT_EQ(run.selection->ranking.size(), select_alone.ranking.size());
  for (std::size_t i = 0; i < select_alone.ranking.size(); ++i) {
    EXPECT_EQ(run.selection->ranking[i].label, select_alone.ranking[i].label);
    EXPECT_EQ(run.selection->ranking[i].objective, select_alone.ranking[i].objective);
  }
  ASSERT_EQ(run.selection->outside_cases.size(), select_alone.outside_cases.size());
  for (std::size_t i = 0; i < select_alone.outside_cases.size(); ++i)
    EXPECT_EQ(run.selection->outside_cases[i].rank_if_admitted, select_alone.outside_cases[i].rank_if_admitted);
  const RobustnessResult robust_alone = run_robustness(model(), study, {}, 2);
  ASSERT_EQ(run.robustness->cases.size(), robust_alone.cases.size());
  EXPECT_EQ(run.robustness->cases[0].held_count, robust_alone.cases[0].held_count);
  // Without the search or the Monte Carlo, the plan holds the grid's cases only.
  request.select = request.robustness = false;
  EXPECT_EQ(plan_study_run(model(), study, request).all.header.cases.size(), 2u);
}

// A subset of a plan is the plan of those cases, without resolving anything again.
TEST(StudyRun, PlanSubsetIsThePlanOfThoseCases) {
  const StudyDefinition study = read_study_file(std::string(TRUNKFES_TEST_DATA) + "/select_coarse.toml");
  const StudyPlan all = plan_study(model(), study, {});
  for (const std::vector<int>& ids : std::vector<std::vector<int>>{{8, 12}, {12, 1, 3}, {}}) {
    const StudyPlan sub = plan_subset(all, ids), own = plan_study(model(), study, ids);
    ASSERT_EQ(sub.header.cases.size(), own.header.cases.size());
    for (std::size_t c = 0; c < own.header.cases.size(); ++c) {
      EXPECT_EQ(sub.header.cases[c].c.id, own.header.cases[c].c.id);
      ASSERT_EQ(sub.header.cases[c].c.channels.size(), own.header.cases[c].c.channels.size());
      for (std::size_t k = 0; k < own.header.cases[c].c.channels.size(); ++k)
        EXPECT_EQ(sub.header.cases[c].c.channels[k].muscles, own.header.cases[c].c.channels[k].muscles);
    }
    EXPECT_EQ(sub.header.nominal_index, own.header.nominal_index);
  }
  EXPECT_THROW(plan_subset(plan_study(model(), study, {8}), {12}), InputError);
}

}  // namespace
}  // namespace trunkfes
