// run_select (select.hpp): the channel-set search, exact by monotonicity (docs/select.md).
#include <trunkfes/analysis/select.hpp>

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/parallel_error.hpp>
#include <trunkfes/study/study_settings.hpp>

namespace trunkfes {
namespace {

using Segments = std::vector<std::string>;  // a channel: its segments, sorted

Segments sorted_segments(Segments s) {
  std::sort(s.begin(), s.end());
  return s;
}

bool share_a_segment(const Segments& a, const Segments& b) {
  for (const auto& x : a)
    if (std::find(b.begin(), b.end(), x) != b.end()) return true;
  return false;
}

// One entry a set may hold: a candidate channel on one side of the study (side index), or on
// every side (side -1: a symmetric search, where each side has the same channels).
struct Choice {
  int candidate = 0, side = -1;
};

// A node of the search tree, in preorder: the choices made so far and from which choice on more
// may be added. Its subtree is nodes [index, end_node) and admissible sets [first_set, end_set)
// (itself first when admissible).
struct Node {
  std::vector<int> chosen;  // indices into the choices
  int next = 0;
  bool admissible = false, has_children = false;
  int end_node = 0, first_set = 0, end_set = 0;
  Case own, relaxation;
};

struct Tree {
  std::vector<Choice> choices;
  std::vector<Node> nodes;
  std::vector<int> set_node;  // per admissible set (preorder): its node
};

// Nodes a search may have: the tree holds two cases per node (about a kilobyte), and every set a
// byte per posture.
constexpr long kMaxNodes = 1'000'000;

class TreeBuilder {
 public:
  TreeBuilder(const Model& model, const StudySettings& study, const SelectSettings& select,
              const std::vector<Segments>& candidates, const std::vector<int>& required)
      : model_(model), study_(study), select_(select), candidates_(candidates) {
    const SelectSettings& d = select;
    const int sides = d.symmetric ? 1 : static_cast<int>(study.sides.size());
    for (int side = 0; side < sides; ++side) {
      for (int c = 0; c < static_cast<int>(candidates.size()); ++c) choices_.push_back({c, d.symmetric ? -1 : side});
      for (int r : required) required_.push_back(side * static_cast<int>(candidates.size()) + r);
      if (!d.symmetric) {  // a side's channels are built by the study's rules for that side alone
        one_side_.push_back(study);
        one_side_.back().sides = {study.sides[static_cast<std::size_t>(side)]};
      }
    }
    counts_.assign(static_cast<std::size_t>(sides), 0);
    // Muscles of each candidate's channel on one side (the first): what a node's cases hold.
    for (const Segments& segs : candidates) {
      long m = 0;
      for (const std::string& seg : segs) m += static_cast<long>(segment_muscles(model, study, seg, study.sides.front()).size());
      candidate_muscles_.push_back(m);
    }
  }

  // The search's size, counted without building it: partial sets that hold an admissible set
  // below them (at most), admissible sets, and the bytes of their nodes' cases.
  SelectSize size() {
    SelectSize z;
    count(required_, 0, z);
    return z;
  }

  Tree build() {
    SelectSize z;
    count(required_, 0, z);
    if (z.nodes > kMaxNodes)
      throw InputError(study_.file + ": [select]: the search has more than " + std::to_string(kMaxNodes) +
                       " partial sets to walk: narrow the candidates or channels_per_side" +
                       (select_.symmetric ? "" : ", or search symmetric sets"));
    add(required_, 0);
    tree_.choices = choices_;
    return std::move(tree_);
  }

 private:
  int side_index(int choice) const { return std::max(0, choices_[static_cast<std::size_t>(choice)].side); }
  const Segments& segments(int choice) const {
    return candidates_[static_cast<std::size_t>(choices_[static_cast<std::size_t>(choice)].candidate)];
  }

  // j may join `chosen`: not already in (required), its side not full, no segment twice on a side.
  bool compatible(const std::vector<int>& chosen, int j) const {
    if (std::find(required_.begin(), required_.end(), j) != required_.end()) return false;
    int on_side = 0;
    for (int c : chosen) {
      if (side_index(c) != side_index(j)) continue;
      ++on_side;
      if (share_a_segment(segments(c), segments(j))) return false;
    }
    return on_side < select_.max_per_side;
  }

  // Channels per side of `chosen`; whether each is in range, and whether each can still reach the
  // smallest size with the choices from `next` on.
  void side_counts(const std::vector<int>& chosen) {
    std::fill(counts_.begin(), counts_.end(), 0);
    for (int c : chosen) ++counts_[static_cast<std::size_t>(side_index(c))];
  }
  bool admissible(const std::vector<int>& chosen) {
    side_counts(chosen);
    return std::all_of(counts_.begin(), counts_.end(),
                       [&](int k) { return k >= select_.min_per_side && k <= select_.max_per_side; });
  }
  bool can_complete(const std::vector<int>& chosen, int next) {
    side_counts(chosen);
    for (int j = next; j < static_cast<int>(choices_.size()); ++j) ++counts_[static_cast<std::size_t>(side_index(j))];
    return std::all_of(counts_.begin(), counts_.end(), [&](int k) { return k >= select_.min_per_side; });
  }

  // The subtree of (chosen, next) into z, counted up to just past kMaxNodes nodes: its nodes, its
  // admissible sets and the bytes its nodes' two cases take (node_bytes).
  void count(const std::vector<int>& chosen, int next, SelectSize& z) {
    if (z.nodes > kMaxNodes || !can_complete(chosen, next)) return;
    ++z.nodes;
    if (admissible(chosen)) ++z.sets;
    z.tree_bytes += node_bytes(chosen, next);
    for (int j = next; j < static_cast<int>(choices_.size()) && z.nodes <= kMaxNodes; ++j) {
      if (!compatible(chosen, j)) continue;
      std::vector<int> c = chosen;
      c.push_back(j);
      count(c, j + 1, z);
    }
  }

  // What a node holds on the heap: its choices and two cases (its own channels, and the
  // relaxation's: those plus each segment still to choose alone), a channel being its name and its
  // muscles, every block with the allocator's 16 bytes.
  double node_bytes(const std::vector<int>& chosen, int next) const {
    constexpr double kBlock = 16, kChannel = sizeof(Channel) + 32 + kBlock;  // the name: one block past the short-string buffer
    const double sides = select_.symmetric ? static_cast<double>(study_.sides.size()) : 1.0;
    double muscles = 0, channels = 0;
    for (int c : chosen) {
      muscles += sides * static_cast<double>(
                             candidate_muscles_[static_cast<std::size_t>(choices_[static_cast<std::size_t>(c)].candidate)]);
      channels += sides;
    }
    double relaxation_muscles = muscles, relaxation_channels = channels;
    for (int j = next; j < static_cast<int>(choices_.size()); ++j)
      if (compatible(chosen, j)) {  // counted once per candidate (an upper bound: segments repeat)
        relaxation_muscles +=
            sides *
            static_cast<double>(candidate_muscles_[static_cast<std::size_t>(choices_[static_cast<std::size_t>(j)].candidate)]);
        relaxation_channels += sides;
      }
    return static_cast<double>(sizeof(Node)) + 4.0 * static_cast<double>(chosen.size()) + kBlock +
           (channels + relaxation_channels) * (kChannel + kBlock) + 4.0 * (muscles + relaxation_muscles) + 4 * kBlock;
  }

  // The case of choices' channels: each on its side, or (symmetric) on every side.
  Case make_case(const std::vector<std::pair<Segments, int>>& channels) const {
    if (select_.symmetric) {
      CaseDefinition def;
      for (const auto& [segs, side] : channels) def.channels.push_back(segs);
      return build_case(model_, study_, def);
    }
    Case c;
    for (std::size_t side = 0; side < one_side_.size(); ++side) {
      CaseDefinition def;
      for (const auto& [segs, at] : channels)
        if (at == static_cast<int>(side)) def.channels.push_back(segs);
      const Case part = build_case(model_, one_side_[side], def);
      c.channels.insert(c.channels.end(), part.channels.begin(), part.channels.end());
    }
    return c;
  }

  // Adds the node (chosen, next) and its subtree; false (nothing added) when no admissible set
  // lies in it.
  bool add(const std::vector<int>& chosen, int next) {
    if (!can_complete(chosen, next)) return false;
    const std::size_t index = tree_.nodes.size();
    tree_.nodes.emplace_back();
    const int first_set = static_cast<int>(tree_.set_node.size());
    const bool is_set = admissible(chosen);
    if (is_set) tree_.set_node.push_back(static_cast<int>(index));
    bool children = false;
    for (int j = next; j < static_cast<int>(choices_.size()); ++j) {
      if (!compatible(chosen, j)) continue;
      std::vector<int> c = chosen;
      c.push_back(j);
      children |= add(c, j + 1);
    }
    if (!is_set && !children) {
      tree_.nodes.resize(index);
      return false;
    }
    Node& n = tree_.nodes[index];
    n.chosen = chosen;
    n.next = next;
    n.admissible = is_set;
    n.has_children = children;
    n.end_node = static_cast<int>(tree_.nodes.size());
    n.first_set = first_set;
    n.end_set = static_cast<int>(tree_.set_node.size());
    std::vector<std::pair<Segments, int>> own;
    own.reserve(chosen.size());
    for (int c : chosen) own.emplace_back(segments(c), choices_[static_cast<std::size_t>(c)].side);
    n.own = make_case(own);
    if (children) {
      // The relaxation: the chosen channels, and every segment that a completion may add on a
      // channel of its own (on its side).
      std::vector<std::pair<Segments, int>> relaxed = own;
      std::set<std::pair<std::string, int>> added;
      for (int j = next; j < static_cast<int>(choices_.size()); ++j)
        if (compatible(chosen, j))
          for (const auto& seg : segments(j))
            if (added.insert({seg, choices_[static_cast<std::size_t>(j)].side}).second)
              relaxed.push_back({{seg}, choices_[static_cast<std::size_t>(j)].side});
      n.relaxation = make_case(relaxed);
    }
    return true;
  }

  const Model& model_;
  const StudySettings& study_;
  const SelectSettings& select_;
  const std::vector<Segments>& candidates_;
  std::vector<Choice> choices_;
  std::vector<int> required_;            // choice indices
  std::vector<StudySettings> one_side_;  // per side, the study with that side alone (asymmetric)
  std::vector<int> counts_;              // scratch: channels per side
  std::vector<long> candidate_muscles_;  // per candidate: its channel's muscles on one side
  Tree tree_;
};

// One posture's verdicts for every admissible set (into feasible[set][g]), by the walk over the
// tree: a node's own QP, then its relaxation's, descending only when neither decides.
void walk_posture(const Tree& tree, std::size_t g, SeatedWorkspace& ws, const PostureSolution& sol, SetVerdicts& verdicts,
                  SelectProof& proof) {
  std::size_t i = 0;
  while (i < tree.nodes.size()) {
    const Node& n = tree.nodes[i];
    const long below = n.end_set - n.first_set - (n.admissible ? 1 : 0);  // admissible sets strictly below
    // A set's own QP: its verdict, and, when feasible, that of every set below. (A partial set
    // below the smallest size is not solved: on the reference search it decided 1 % of the
    // verdicts for 14 % of the QPs.)
    bool own_feasible = false;
    if (n.admissible) {
      ++proof.own_qps;
      ++proof.solved;
      own_feasible = holds_evaluated_posture(n.own, sol, ws);
    }
    if (own_feasible) {  // every set below holds it too: its channels and more
      for (int s = n.first_set; s < n.end_set; ++s) verdicts.mark_held(static_cast<std::size_t>(s), g);
      proof.by_subset += below;
      i = static_cast<std::size_t>(n.end_node);
      continue;
    }
    if (n.has_children) {
      ++proof.relaxation_qps;
      if (!holds_evaluated_posture(n.relaxation, sol, ws)) {  // no set below can hold it: each is a restriction of the relaxation
        proof.by_relaxation += below;
        i = static_cast<std::size_t>(n.end_node);
        continue;
      }
    }
    ++i;
  }
}

void add_proof(SelectProof& total, const SelectProof& part) {
  total.own_qps += part.own_qps;
  total.relaxation_qps += part.relaxation_qps;
  total.solved += part.solved;
  total.by_subset += part.by_subset;
  total.by_relaxation += part.by_relaxation;
}

// Each sample's verdicts at the posture evaluated into ws and sol (its own walk, the sample's
// capacity and required moments): the sets holding it in at least `probability` of them, marked
// in `robust`. Scratch: `one` (a posture's verdicts), `count` (per set).
struct RobustWalk {
  const PostureSampler* sampler = nullptr;
  double probability = 0.9;
  SetVerdicts* robust = nullptr;
};
long walk_samples(const Model& model, const SeatedSetup& setup, const Tree& tree, const RobustWalk& rw, std::size_t g,
                  SeatedWorkspace& ws, const PostureSolution& sol) {
  PostureBasis basis;
  posture_basis(model, setup, ws, sol, rw.sampler->moves_gravity(), basis);
  PostureSolution varied = sol;
  SetVerdicts one;
  SelectProof proof;
  std::vector<int> count(rw.robust->sets, 0);
  for (long k = 0; k < rw.sampler->samples(); ++k) {
    rw.sampler->apply(k, basis, ws, varied.required_moment);
    one.reset(rw.robust->sets, 1);
    walk_posture(tree, 0, ws, varied, one, proof);
    for (std::size_t s = 0; s < count.size(); ++s) count[s] += one.holds(s, 0) ? 1 : 0;
  }
  const double needed = rw.probability * static_cast<double>(rw.sampler->samples());
  for (std::size_t s = 0; s < count.size(); ++s)
    if (count[s] >= needed) rw.robust->mark_held(s, g);
  return proof.own_qps + proof.relaxation_qps;
}

// Every posture walked, in parallel into fixed slots; also case 1's feasible count, and with
// rw.sampler each sample's walk.
void walk_grid(const Model& model, const StudyPlan& plan, const Tree& tree, const Case& case1, int threads,
               const PostureShare& share, SetVerdicts& verdicts, std::vector<std::uint8_t>& case1_feasible, SelectProof& proof,
               const RobustWalk& rw, long& robust_qps, const std::function<void(long, long)>& progress) {
  const StudyResult& h = plan.header;
  const long nr = static_cast<long>(h.roll_deg.size()), total = static_cast<long>(h.pitch_deg.size()) * nr;
  case1_feasible.assign(static_cast<std::size_t>(total), 0);
  std::vector<SelectProof> parts(static_cast<std::size_t>(std::max(1, threads > 0 ? threads : omp_get_max_threads())));
  std::vector<long> sample_qps(parts.size(), 0);
  std::atomic<long> walked{0};
  ParallelError error;
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(static_cast<int>(parts.size()), model);
  std::vector<PostureSolution> solutions(parts.size());
#pragma omp parallel num_threads(static_cast <int>(parts.size()))
  {
    SeatedWorkspace& ws = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
    PostureSolution& sol = solutions[static_cast<std::size_t>(omp_get_thread_num())];
    SelectProof& mine = parts[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 4)
    for (long g = 0; g < total; ++g) {
      if (g % share.count != share.index) continue;  // another process's posture
      try {
        evaluate_seated_posture(model, plan.setup, h.pitch_deg[static_cast<std::size_t>(g / nr)] * kDeg,
                                h.roll_deg[static_cast<std::size_t>(g % nr)] * kDeg, ws, sol);
        walk_posture(tree, static_cast<std::size_t>(g), ws, sol, verdicts, mine);
        case1_feasible[static_cast<std::size_t>(g)] = holds_evaluated_posture(case1, sol, ws) ? 1 : 0;
        if (rw.sampler)  // after case 1: the samples overwrite ws.capacity
          sample_qps[static_cast<std::size_t>(omp_get_thread_num())] +=
              walk_samples(model, plan.setup, tree, rw, static_cast<std::size_t>(g), ws, sol);
      } catch (...) {
        error.record(g);  // the lowest posture's error, whatever the thread count
      }
      const long done = walked.fetch_add(1) + 1;
      if (progress && omp_get_thread_num() == 0) progress(done, total);  // one thread tells
    }
  }
  error.rethrow();
  if (progress) progress(total, total);
  for (const auto& p : parts) add_proof(proof, p);
  for (long q : sample_qps) robust_qps += q;
  if (!share.merge) return;
  // Every process's verdicts and counts, combined: case 1's bits ride after the sets' words, the
  // robust verdicts after those.
  std::vector<std::uint64_t>& words = verdicts.words;
  const std::size_t set_words = words.size(), case1_words = (static_cast<std::size_t>(total) + 63) / 64;
  words.resize(set_words + case1_words, 0);
  for (std::size_t g = 0; g < case1_feasible.size(); ++g)
    if (case1_feasible[g]) words[set_words + g / 64] |= std::uint64_t{1} << (g % 64);
  if (rw.robust) words.insert(words.end(), rw.robust->words.begin(), rw.robust->words.end());
  std::vector<long> counts = {proof.own_qps,   proof.relaxation_qps, proof.solved,
                              proof.by_subset, proof.by_relaxation,  robust_qps};
  share.merge(words, counts);
  for (std::size_t g = 0; g < case1_feasible.size(); ++g) case1_feasible[g] = (words[set_words + g / 64] >> (g % 64)) & 1u;
  if (rw.robust) std::copy(words.begin() + static_cast<long>(set_words + case1_words), words.end(), rw.robust->words.begin());
  words.resize(set_words);
  robust_qps = counts[5];
  proof.own_qps = counts[0];
  proof.relaxation_qps = counts[1];
  proof.solved = counts[2];
  proof.by_subset = counts[3];
  proof.by_relaxation = counts[4];
}

// The Pareto front over (feasible %, load at nominal, forward flexion held), all to be maximised:
// the sets no other set dominates (at least as good on all three, better on one).
std::vector<int> pareto_front(const std::vector<ChannelSet>& ranking) {
  auto key = [](const ChannelSet& s) {
    return std::array<double, 3>{s.feasible_percent_of_case1, s.load_at_nominal,
                                 std::isnan(s.extent.max_flexion_deg) ? 0.0 : s.extent.max_flexion_deg};
  };
  std::vector<std::array<double, 3>> k;
  k.reserve(ranking.size());
  for (const auto& s : ranking) k.push_back(key(s));
  std::vector<int> front;
  for (std::size_t i = 0; i < k.size(); ++i) {
    bool dominated = false;
    for (std::size_t j = 0; j < k.size() && !dominated; ++j)
      dominated = k[j][0] >= k[i][0] && k[j][1] >= k[i][1] && k[j][2] >= k[i][2] && k[j] != k[i];
    if (!dominated) front.push_back(static_cast<int>(i));
  }
  return front;
}

double score_value(const ChannelSet& s, SelectScore score) {
  auto reach = [](double deg) { return std::isnan(deg) ? 0.0 : deg; };  // nominal not held: no range
  switch (score) {
    case SelectScore::Feasible:
      return s.feasible_percent_of_case1;
    case SelectScore::Flexion:
      return reach(s.extent.max_flexion_deg);
    case SelectScore::Extension:
      return reach(s.extent.max_extension_deg);
    case SelectScore::LateralBend:
      return reach(s.extent.max_lateral_bend_deg);
    case SelectScore::LoadAtNominal:
      return s.load_at_nominal;
    case SelectScore::RobustFeasible:
      return std::isnan(s.robust_percent_of_case1) ? 0.0 : s.robust_percent_of_case1;
  }
  return 0.0;
}

std::vector<double> objective_of(const ChannelSet& s, const SelectSettings& d) {
  if (!d.lexicographic.empty()) {
    std::vector<double> v;
    for (SelectScore sc : d.lexicographic) v.push_back(score_value(s, sc));
    return v;
  }
  double sum = 0;
  for (const auto& [sc, w] : d.weights) sum += w * score_value(s, sc);
  return {sum};
}

// The study case whose channels are exactly the set's, or 0.
int matching_case(const StudySettings& study, std::vector<Segments> channels) {
  for (auto& c : channels) c = sorted_segments(c);
  std::sort(channels.begin(), channels.end());
  for (const auto& c : study.cases) {
    std::vector<Segments> own;
    for (const auto& ch : c.channels) own.push_back(sorted_segments(ch));
    std::sort(own.begin(), own.end());
    if (own == channels) return c.id;
  }
  return 0;
}

// One side's channels of a set whose sides all have the same channels (every set of a symmetric
// search); empty when its sides differ (no study case can equal it: the cases are symmetric).
std::vector<Segments> set_channels_if_symmetric(const ChannelSet& set, const std::vector<Segments>& candidates) {
  std::map<int, std::vector<int>> by_side;
  for (std::size_t i = 0; i < set.candidates.size(); ++i) by_side[set.sides[i]].push_back(set.candidates[i]);
  for (const auto& [side, list] : by_side)
    if (list != by_side.begin()->second) return {};
  std::vector<Segments> channels;
  for (int c : by_side.begin()->second) channels.push_back(candidates[static_cast<std::size_t>(c)]);
  return channels;
}

// Scores of every set from its verdicts, and its hand load at nominal (an LP), in parallel.
void score_sets(const Model& model, const StudyPlan& plan, const SelectSettings& select, const Tree& tree,
                const std::vector<Segments>& candidates, int case1_count, int threads, const SetVerdicts& verdicts,
                const SetVerdicts* robust, std::vector<ChannelSet>& sets) {
  const StudyResult& h = plan.header;
  const double p0 = h.pitch_deg[static_cast<std::size_t>(h.nominal_index) / h.roll_deg.size()] * kDeg;
  const double r0 = h.roll_deg[static_cast<std::size_t>(h.nominal_index) % h.roll_deg.size()] * kDeg;
  const long n = static_cast<long>(sets.size());
  ParallelError error;
  const int team = threads > 0 ? threads : omp_get_max_threads();
  std::vector<SeatedWorkspace> workspaces = per_thread<SeatedWorkspace>(team, model);
#pragma omp parallel num_threads(team)
  {
    SeatedWorkspace& ws = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 16)
    for (long s = 0; s < n; ++s) {
      try {
        ChannelSet& set = sets[static_cast<std::size_t>(s)];
        const Node& node = tree.nodes[static_cast<std::size_t>(tree.set_node[static_cast<std::size_t>(s)])];
        std::vector<bool> map(verdicts.postures);
        for (std::size_t g = 0; g < map.size(); ++g) map[g] = verdicts.holds(static_cast<std::size_t>(s), g);
        set.feasible_count = static_cast<int>(std::count(map.begin(), map.end(), true));
        set.feasible_percent_of_case1 = case1_count > 0 ? 100.0 * set.feasible_count / case1_count : 0.0;
        set.extent = feasible_region_extent(h.pitch_deg, h.roll_deg, h.nominal_index, map);
        if (robust) {
          set.robust_count = 0;
          for (std::size_t g = 0; g < map.size(); ++g) set.robust_count += robust->holds(static_cast<std::size_t>(s), g) ? 1 : 0;
          set.robust_percent_of_case1 = case1_count > 0 ? 100.0 * set.robust_count / case1_count : 0.0;
        }
        set.load_at_nominal = set.extent.nominal_feasible ? solve_posture(model, plan.setup, node.own, p0, r0, ws).max_load : 0.0;
        set.objective = objective_of(set, select);
        const std::vector<Segments> channels = set_channels_if_symmetric(set, candidates);
        set.reference_case = channels.empty() ? 0 : matching_case(h.study, channels);
      } catch (...) {
        error.record(s);  // the first set's error, whatever the thread count
      }
    }
  }
  error.rethrow();
}

// The study's cases no set equals, solved as `study` solves them, scored and placed.
std::vector<SelectResult::OutsideCase> outside_cases(const Model& model, const StudyPlan& plan, const SelectSettings& select,
                                                     const RobustnessSettings& robustness, const std::vector<ChannelSet>& ranking,
                                                     int threads, int case1_count) {
  const StudySettings& study = plan.header.study;
  std::vector<int> ids;
  for (const auto& c : study.cases)
    if (std::none_of(ranking.begin(), ranking.end(), [&](const ChannelSet& s) { return s.reference_case == c.id; }))
      ids.push_back(c.id);
  std::vector<SelectResult::OutsideCase> out;
  if (ids.empty()) return out;
  const StudyResult solved = run_study(model, plan_subset(plan, ids), threads);
  // Their robust score from the same samples (robustness's QP is the study's).
  std::vector<RobustnessCase> robust;
  if (select.robust_samples > 0) robust = run_robustness(model, plan, robustness, ids, threads, select.robust_samples).cases;
  for (const CaseResult& c : solved.cases) {
    if (std::find(ids.begin(), ids.end(), c.c.id) == ids.end()) continue;  // case 1 runs with any study
    SelectResult::OutsideCase o;
    o.id = c.c.id;
    ChannelSet& s = o.scores;
    s.label = channel_set_label(c.c, study);
    s.channels_per_side = static_cast<int>(channels_per_side(c.c, study));
    s.feasible_count = c.feasible_count;
    s.feasible_percent_of_case1 = c.feasible_percent_of_case1;
    s.extent = {c.nominal_feasible, c.max_flexion_deg, c.max_extension_deg, c.max_lateral_bend_deg};
    s.load_at_nominal = c.nominal_feasible ? c.load_at_nominal : 0.0;
    for (const RobustnessCase& rc : robust)
      if (rc.c.id == c.c.id) {
        s.robust_count = rc.robust_count;
        s.robust_percent_of_case1 = case1_count > 0 ? 100.0 * rc.robust_count / case1_count : 0.0;
      }
    s.objective = objective_of(s, select);
    s.reference_case = c.c.id;
    s.search_index = -1;
    o.rank_if_admitted =
        1 + std::count_if(ranking.begin(), ranking.end(), [&](const ChannelSet& r) { return r.objective > s.objective; });
    out.push_back(o);
  }
  return out;
}

}  // namespace

std::vector<std::vector<std::string>> select_candidates(const StudySettings& study, const SelectSettings& select) {
  const SelectSettings& d = select;
  std::vector<Segments> out;
  // Channels compare as segment sets; each keeps the order it was first written in (for labels).
  auto same = [](const Segments& a, const Segments& b) { return sorted_segments(a) == sorted_segments(b); };
  auto add = [&](const Segments& c) {
    if (std::none_of(out.begin(), out.end(), [&](const Segments& o) { return same(o, c); })) out.push_back(c);
  };
  if (!d.candidates.empty()) {
    for (const auto& c : d.candidates) add(c);
  } else {
    for (const auto& c : study.cases)
      for (const auto& ch : c.channels) add(ch);
    for (const auto& seg : study.segment_order) add({seg});
  }
  auto excluded = [&](const Segments& c) {
    return std::any_of(d.excluded.begin(), d.excluded.end(), [&](const Segments& e) { return same(e, c); });
  };
  for (const auto& r : d.required) {
    if (excluded(r)) throw InputError(study.file + ": [select]: a required channel is also excluded");
    add(r);
  }
  out.erase(std::remove_if(out.begin(), out.end(), excluded), out.end());
  return out;
}

namespace {
// The required channels as indices into the candidates, ascending; InputError when two share a segment.
std::vector<int> required_candidates(const StudySettings& study, const SelectSettings& select,
                                     const std::vector<Segments>& candidates) {
  std::vector<int> required;
  for (const auto& r : select.required) {
    const auto at = std::find_if(candidates.begin(), candidates.end(),
                                 [&](const Segments& c) { return sorted_segments(c) == sorted_segments(r); });
    required.push_back(static_cast<int>(at - candidates.begin()));
  }
  std::sort(required.begin(), required.end());
  for (std::size_t a = 0; a < required.size(); ++a)
    for (std::size_t b = a + 1; b < required.size(); ++b)
      if (share_a_segment(candidates[static_cast<std::size_t>(required[a])], candidates[static_cast<std::size_t>(required[b])]))
        throw InputError(study.file + ": [select]: two required channels share a segment");
  return required;
}

// A set whose sides differ holds different postures either side of roll: its grid must have both.
void check_roll_grid_for_asymmetric_sets(const StudySettings& study, const SelectSettings& select,
                                         const std::vector<double>& roll_deg) {
  if (select.symmetric) return;
  for (double r : roll_deg)
    if (std::none_of(roll_deg.begin(), roll_deg.end(),
                     [&](double o) { return std::abs(o + r) <= 1e-9 * std::max(1.0, std::abs(r)); })) {
      std::ostringstream os;
      os << study.file << ": [select] symmetric = false needs a roll grid over both sides (roll " << r << " deg has no " << -r
         << "): a set whose sides differ is not the same either side of roll";
      throw InputError(os.str());
    }
}

// The tree's admissible sets as ChannelSets, in search order: candidates and sides, the label
// ("ES, EO+IO" or, for sets whose sides differ, "r: ES, QL; l: ES, EO+IO"), channels per side.
std::vector<ChannelSet> channel_sets_of(const Tree& tree, const std::vector<Segments>& candidates, const StudySettings& study) {
  std::vector<ChannelSet> sets(tree.set_node.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const Node& node = tree.nodes[static_cast<std::size_t>(tree.set_node[s])];
    std::vector<std::pair<int, int>> entries;  // (side, candidate), in that order
    for (int c : node.chosen)
      entries.emplace_back(tree.choices[static_cast<std::size_t>(c)].side, tree.choices[static_cast<std::size_t>(c)].candidate);
    std::sort(entries.begin(), entries.end());
    std::vector<int> per_side(study.sides.size(), 0);
    int last_side = -2;
    for (const auto& [side, c] : entries) {
      sets[s].candidates.push_back(c);
      sets[s].sides.push_back(side);
      per_side[static_cast<std::size_t>(std::max(0, side))]++;
      std::string name;
      for (const auto& seg : candidates[static_cast<std::size_t>(c)]) name += (name.empty() ? "" : "+") + seg;
      std::string& label = sets[s].label;
      if (side != last_side && side >= 0)
        label += (label.empty() ? "" : "; ") + study.sides[static_cast<std::size_t>(side)] + ": " + name;
      else
        label += (label.empty() ? "" : ", ") + name;
      last_side = side;
    }
    sets[s].channels_per_side = *std::max_element(per_side.begin(), per_side.end());
    sets[s].search_index = static_cast<int>(s);
  }
  return sets;
}
}  // namespace

SelectSize select_size(const Model& model, const StudyPlan& plan, const SelectSettings& select) {
  const StudySettings& study = plan.header.study;
  if (!select.present) throw InputError(study.file + ": no [select] section: nothing to search");
  const std::vector<std::vector<std::string>> candidates = select_candidates(study, select);
  const std::vector<int> required = required_candidates(study, select, candidates);
  SelectSize z = TreeBuilder(model, study, select, candidates, required).size();
  z.postures = static_cast<long>(plan.header.pitch_deg.size() * plan.header.roll_deg.size());
  const double sets = static_cast<double>(z.sets), postures = static_cast<double>(z.postures);
  // A set: its entry, its candidates and sides, label and objective (each a heap block), its place
  // in the tree, and its ranking.csv line twice (the stream and its text) when written.
  const double channels =
      static_cast<double>(select.max_per_side) * (select.symmetric ? 1.0 : static_cast<double>(study.sides.size()));
  const double per_set =
      static_cast<double>(sizeof(ChannelSet)) + 8.0 * channels + 12.0 * channels + 4 * 16.0 + 8 + 4 + 2 * 160.0;
  const double words = std::ceil(sets / 64.0) * 8.0 * postures * (select.robust_samples > 0 ? 2.0 : 1.0);
  z.memory_bytes = z.tree_bytes + sets * per_set + words;
  // ranking.csv's line and the Pareto figure's point (SVG) per set; the report and ranking.json.
  z.disk_bytes = sets * (95.0 + 475.0) + 0.3e6;
  return z;
}

// QPs per verdict a walk solves, the rest decided by monotonicity: 0.32 on the reference search
// (4 a side), 0.23 for each of its robust samples.
constexpr double kQpsPerVerdict = 0.3;

double estimated_select_seconds(const Model& model, const StudyPlan& study_plan, const SelectSettings& select,
                                const SelectSize& size, int threads) {
  const PostureTiming t = measure_posture_timing(model, plan_subset(study_plan, {1}));
  const double models = 1.0 + static_cast<double>(std::max(0L, select.robust_samples));  // the nominal and each sample's walk
  const double per_posture = t.evaluate_seconds + kQpsPerVerdict * static_cast<double>(size.sets) * t.qp_seconds * models;
  const int team = threads > 0 ? threads : omp_get_max_threads();
  return per_posture * static_cast<double>(size.postures) / team;
}

SelectResult run_select(const Model& model, const StudyPlan& study_plan, const SelectSettings& select,
                        const RobustnessSettings& robustness, int threads, const PostureShare& share,
                        const std::function<void(long, long)>& progress) {
  const StudySettings& study = study_plan.header.study;
  if (!select.present) throw InputError(study.file + ": no [select] section: nothing to search");
  SelectResult res;
  res.settings = select;
  res.candidates = select_candidates(study, select);
  const std::vector<int> required = required_candidates(study, select, res.candidates);
  if (share.count < 1 || share.index < 0 || share.index >= share.count)
    throw InputError("select: process " + std::to_string(share.index) + " of " + std::to_string(share.count) + " does not exist");
  const StudyPlan plan = plan_subset(study_plan, {1});
  check_grid_inside_model(model, plan);  // every process, before any solve: the same error everywhere
  check_roll_grid_for_asymmetric_sets(study, select, plan.header.roll_deg);
  res.header = plan.header;
  const Tree tree = TreeBuilder(model, study, select, res.candidates, required).build();
  if (tree.set_node.empty())
    throw InputError(study.file + ": [select]: no admissible set (too few compatible candidates for the channels per side)");
  const std::size_t postures = res.header.pitch_deg.size() * res.header.roll_deg.size();
  std::vector<ChannelSet> sets = channel_sets_of(tree, res.candidates, study);
  res.verdicts.reset(sets.size(), postures);
  // The robust score's samples: each posture's walk is repeated under every sample.
  std::optional<PostureSampler> sampler;
  RobustWalk rw;
  if (select.robust_samples > 0) {
    sampler.emplace(model, plan, robustness, select.robust_samples);
    res.robust_samples = select.robust_samples;
    res.robust_probability = robustness.probability;
    res.robust.reset(sets.size(), postures);
    rw = {&*sampler, robustness.probability, &res.robust};
  }
  walk_grid(model, plan, tree, plan.header.cases.front().c, threads, share, res.verdicts, res.case1_feasible, res.proof, rw,
            res.robust_qps, progress);
  res.case1_feasible_count = static_cast<int>(std::count(res.case1_feasible.begin(), res.case1_feasible.end(), std::uint8_t{1}));
  score_sets(model, plan, select, tree, res.candidates, res.case1_feasible_count, threads, res.verdicts,
             sampler ? &res.robust : nullptr, sets);
  res.proof.sets = static_cast<long>(sets.size());
  res.proof.postures = static_cast<long>(postures);
  res.proof.verdicts = res.proof.sets * res.proof.postures;
  // Best first; equal objectives keep the search's (candidate) order.
  std::stable_sort(sets.begin(), sets.end(), [](const ChannelSet& a, const ChannelSet& b) { return a.objective > b.objective; });
  res.ranking = std::move(sets);
  res.pareto_front = pareto_front(res.ranking);
  res.outside_cases = outside_cases(model, study_plan, select, robustness, res.ranking, threads, res.case1_feasible_count);
  return res;
}

}  // namespace trunkfes
