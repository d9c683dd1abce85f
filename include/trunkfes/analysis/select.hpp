// `trunkfes select`: the best stimulation channel set, by exhaustive search. Every
// admissible set of the study's [select] candidates (channels per side in range, no segment in two
// channels of a side, the required channels in, the excluded ones out; the same channels on every
// side, or, with `symmetric = false`, each side its own) gets
// its exact feasibility at every grid posture, and from it every score: feasible postures (count,
// % of case 1), forward flexion, extension and lateral bend held (in the region connected to the
// nominal posture) and the maximum hand load at nominal. Sets are then ranked by the objective.
//
// Exact without solving every set at every posture, by monotonicity (docs/select.md): a channel
// set can hold every posture any of its subsets holds (the extra channels stay off), and none that
// its relaxation cannot, the relaxation being the chosen channels plus every segment of the
// candidates still to choose on a channel of its own (any completion's excitations are one choice
// of the relaxation's: tied segments share a value). At each posture a depth-first walk over the
// tree of partial sets solves an admissible set's own QP (feasible: every set below it is
// feasible too) and a node's relaxation's (infeasible: every set below it is infeasible),
// descending only when neither decides. The QP is the study's: a set's verdicts are those `trunkfes study` gives the same
// channels. Postures run in parallel into fixed slots: results do not depend on the thread count.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {

// The scores `trunkfes select` ranks channel sets by (every one is reported, whichever ranks).
// robust_feasible: the postures held in at least [robustness] probability of [select]
// robust_samples samples (% of case 1's nominal postures).
enum class SelectScore { Feasible, Flexion, Extension, LateralBend, LoadAtNominal, RobustFeasible };
inline constexpr const char* kSelectScoreNames[6] = {"feasible",     "flexion",         "extension",
                                                     "lateral_bend", "load_at_nominal", "robust_feasible"};

// [select]: the channel-set search.
struct SelectSettings {
  bool present = false;  // the study file has a [select] section
  // Candidate channels, each the segments one electrode drives (one channel per side); empty: every
  // channel the study's cases use and every segment alone.
  std::vector<std::vector<std::string>> candidates;
  int min_per_side = 4, max_per_side = 4;                    // channels per side ("channels_per_side = 4" or "3..6")
  bool symmetric = true;                                     // the same channels on every side
  std::vector<std::vector<std::string>> required, excluded;  // channels every set has / no set has
  // The objective: a weighted sum of scores (weights >= 0; a single score has weight 1), or, when
  // `lexicographic` is not empty, those scores in order.
  std::vector<std::pair<SelectScore, double>> weights = {{SelectScore::Feasible, 1.0}};
  std::vector<SelectScore> lexicographic;
  int top = 20;  // sets listed as the top in ranking.json
  // > 0: every set also gets robust_feasible over the first this many of [robustness]'s samples
  // (each sample a search of its own: the time grows about this many times).
  long robust_samples = 0;
};

struct ChannelSet {
  // Its channels: indices into SelectResult::candidates, each on the study side `sides` gives
  // (index into StudySettings::sides), or -1 (every side: a symmetric search); ordered by side,
  // then candidate.
  std::vector<int> candidates, sides;
  // The channels: one side's for a symmetric set ("ES, EO+IO, G1+G2+G3, IL+PM"), each side's
  // otherwise ("r: ES, QL; l: ES, EO+IO").
  std::string label;
  int channels_per_side = 0;  // the most on any side
  int feasible_count = 0;
  double feasible_percent_of_case1 = 0;
  RegionExtent extent;            // flexion, extension, lateral bend held (deg; NaN if nominal is not held)
  double load_at_nominal = 0;     // N; 0 when nominal is not held
  std::vector<double> objective;  // the weighted sum (one value), or the lexicographic scores in order
  int reference_case = 0;         // the study case with exactly these channels; 0 if none
  int search_index = 0;           // its place in the search's order (SetVerdicts' set index)
  // With [select] robust_samples: the postures it holds in at least [robustness] probability of
  // the samples, and as % of case 1's nominal postures (-1 and NaN without).
  int robust_count = -1;
  double robust_percent_of_case1 = std::numeric_limits<double>::quiet_NaN();
};

// Whether each set holds each grid posture, one bit each: a search's verdicts take sets x
// postures / 8 bytes. Posture-major, so that the threads walking different postures never write
// the same word.
struct SetVerdicts {
  std::size_t sets = 0, postures = 0, words_per_posture = 0;
  std::vector<std::uint64_t> words;
  void reset(std::size_t set_count, std::size_t posture_count) {
    sets = set_count;
    postures = posture_count;
    words_per_posture = (sets + 63) / 64;
    words.assign(words_per_posture * postures, 0);
  }
  bool holds(std::size_t set, std::size_t g) const { return (words[g * words_per_posture + set / 64] >> (set % 64)) & 1u; }
  void mark_held(std::size_t set, std::size_t g) { words[g * words_per_posture + set / 64] |= std::uint64_t{1} << (set % 64); }
};

// How the verdicts were reached: every (set, posture) pair is solved or proved.
struct SelectProof {
  long sets = 0;            // admissible sets, all evaluated
  long postures = 0;        // grid postures
  long verdicts = 0;        // sets x postures
  long own_qps = 0;         // QPs solved for admissible sets (a feasible one decides the sets below it)
  long relaxation_qps = 0;  // QPs solved for relaxations (an infeasible one decides its subtree)
  long solved = 0;          // verdicts taken from a set's own QP
  long by_subset = 0;       // verdicts proved by a feasible subset
  long by_relaxation = 0;   // verdicts proved by an infeasible relaxation
};

struct SelectResult {
  StudyResult header;                                // the grid (no cases solved)
  SelectSettings settings;                           // the search's [select]
  std::vector<std::vector<std::string>> candidates;  // segment names tied per candidate channel
  std::vector<ChannelSet> ranking;                   // every admissible set, best first (ties: candidate order)
  SetVerdicts verdicts;                              // by ChannelSet::search_index
  bool holds(const ChannelSet& set, std::size_t grid_index) const {
    return verdicts.holds(static_cast<std::size_t>(set.search_index), grid_index);
  }
  int case1_feasible_count = 0;              // the study's case 1: what feasible % is relative to
  std::vector<std::uint8_t> case1_feasible;  // its verdicts per grid index
  // The sets no other set beats on all of feasible postures, load at nominal and forward flexion
  // held while at least equalling it on the others (the Pareto front), as indices into ranking.
  std::vector<int> pareto_front;
  SelectProof proof;
  // The study's cases that are not among the sets (another number of channels a side, a channel
  // that is no candidate, ...), each solved over the grid as `study` solves it and scored as a set
  // is; rank_if_admitted is where its objective would stand among the sets (1 + the sets that
  // beat it), so that every case of the study has its place.
  struct OutsideCase {
    int id = 0;
    ChannelSet scores;  // label, channels per side and every score (no search index)
    long rank_if_admitted = 0;
  };
  std::vector<OutsideCase> outside_cases;
  // With [select] robust_samples: per set and posture, held in at least [robustness] probability
  // of the samples (each sample's verdicts found as the nominal ones are, its own walk), and the
  // QPs those walks took.
  long robust_samples = 0;
  double robust_probability = 0.9;  // [robustness] probability: "held in at least this share"
  SetVerdicts robust;
  long robust_qps = 0;
};

// The candidate channels of a study's [select] (its candidates, or every distinct channel of its
// cases followed by every segment alone; the excluded removed, the required added): throws
// InputError naming the study file when the required channels share a segment or are excluded.
std::vector<std::vector<std::string>> select_candidates(const StudySettings& study, const SelectSettings& select);

// Which grid postures this process walks (those with grid index % count == index), and how the
// processes' verdicts become everyone's (beyond one machine): `merge` gets the
// verdicts of this process's postures as bits (SetVerdicts' words, then case 1's bits by
// posture), 0 where another process walks the posture, and the proof's counts, and must leave in
// both the combination over every process (words: bitwise or; counts: the sum), as
// MPI_Allreduce does. One process
// (count 1, no merge) walks every posture. Every process then scores and ranks the same verdicts,
// so every process holds the same result.
struct PostureShare {
  int index = 0, count = 1;
  std::function<void(std::vector<std::uint64_t>& verdicts, std::vector<long>& counts)> merge;
};

// A search's size before it runs, from counting its partial sets (nothing solved): what a
// command says before it starts, and refuses when it cannot fit.
struct SelectSize {
  long nodes = 0;           // partial sets the walk may visit (at most: those below which no set lies are dropped)
  long sets = 0;            // admissible sets
  long postures = 0;        // grid postures
  double tree_bytes = 0;    // the nodes' cases
  double memory_bytes = 0;  // the search's peak beyond the model: the tree, the sets, their verdict bits and ranking.csv
  double disk_bytes = 0;    // its results folder
};
// InputError as run_select gives it for no [select] or required channels that cannot go together.
SelectSize select_size(const Model& model, const StudyPlan& plan, const SelectSettings& select);
// Wall seconds the search is estimated to take on `threads` threads (<= 0: OpenMP's default): a
// posture evaluation per grid posture and a QP for 30 % of the verdicts of the nominal model and
// of each robust sample (the share the reference search solves, deciding the rest by
// monotonicity), each timed on a few grid postures.
double estimated_select_seconds(const Model& model, const StudyPlan& plan, const SelectSettings& select, const SelectSize& size,
                                int threads);

// Runs the search of `select` over the plan's grid (threads <= 0: OpenMP's default); the plan
// holds every case of its study (plan_study with no case ids): the cases no set equals are solved
// and placed too. `robustness` gives the robust score's samples (select.robust_samples > 0).
// InputError naming the study file when there is no [select], no admissible set, no case 1, or a
// grid posture outside the model's ranges (checked before any solve, by every process).
// `progress(done, total)` is called with the postures walked, from one thread at a time.
SelectResult run_select(const Model& model, const StudyPlan& plan, const SelectSettings& select,
                        const RobustnessSettings& robustness, int threads, const PostureShare& share = {},
                        const std::function<void(long, long)>& progress = {});

}  // namespace trunkfes
