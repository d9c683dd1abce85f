// check_mirror_symmetry (study.hpp): the study's answers at roll -r against its answers at +r.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <trunkfes/model/error.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes {
namespace {

bool close_enough(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= 1e-6 * std::max({1.0, std::abs(a), std::abs(b)});
}

// Narrows the signs s (+1, -1) still possible for a quantity with a(+r) = s a(-r): bit 0 for +1,
// bit 1 for -1.
void narrow_sign(int& allowed, double at_plus, double at_minus) {
  if (!close_enough(at_plus, at_minus)) allowed &= ~1;
  if (!close_enough(at_plus, -at_minus)) allowed &= ~2;
}

int chosen_sign(int allowed) { return allowed & 1 ? 1 : -1; }

// The sample postures (deg): pitch at the grid's ends, quartiles and nominal; roll at the grid's
// largest and middle |roll| (never 0, which mirrors onto itself).
std::vector<std::pair<double, double>> sample_postures(const StudyResult& h) {
  std::vector<double> pitches, rolls;
  const std::size_t np = h.pitch_deg.size(), nr = h.roll_deg.size();
  for (std::size_t i : {std::size_t{0}, np / 4, np / 2, 3 * np / 4, np - 1}) pitches.push_back(h.pitch_deg[i]);
  pitches.push_back(h.pitch_deg[static_cast<std::size_t>(h.nominal_index) / nr]);
  std::size_t widest = 0;
  for (std::size_t j = 0; j < nr; ++j)
    if (std::abs(h.roll_deg[j]) > std::abs(h.roll_deg[widest])) widest = j;
  for (double r : {std::abs(h.roll_deg[widest]), std::abs(h.roll_deg[nr / 2])})
    if (r > 0) rolls.push_back(r);
  std::sort(pitches.begin(), pitches.end());
  pitches.erase(std::unique(pitches.begin(), pitches.end()), pitches.end());
  rolls.erase(std::unique(rolls.begin(), rolls.end()), rolls.end());
  std::vector<std::pair<double, double>> out;
  for (double p : pitches)
    for (double r : rolls) out.emplace_back(p, r);
  return out;
}

// The pairing of a case's channels and muscles with the other side's (channels are side-major:
// build_case writes the first side's channels, then the second's, in the same order). Returns what
// does not pair, or "".
std::string pair_sides(const StudySettings& study, const Case& c, std::vector<int>& channels, std::vector<int>& muscles) {
  const std::size_t n = c.channels.size() / 2;
  std::vector<std::size_t> first(c.channels.size() + 1, 0);
  for (std::size_t k = 0; k < c.channels.size(); ++k) first[k + 1] = first[k] + c.channels[k].muscles.size();
  channels.assign(c.channels.size(), 0);
  muscles.assign(first.back(), 0);
  for (std::size_t k = 0; k < c.channels.size(); ++k) {
    const std::size_t m = k < n ? k + n : k - n;
    const std::string& a = c.channels[k].name;
    const std::string& b = c.channels[m].name;
    const std::string& sa = study.sides[k < n ? 0 : 1];
    const std::string& sb = study.sides[k < n ? 1 : 0];
    if (a.substr(0, a.size() - sa.size()) != b.substr(0, b.size() - sb.size()) ||
        c.channels[k].muscles.size() != c.channels[m].muscles.size())
      return "case " + std::to_string(c.id) + ": channel " + a + " has no mirror image on the other side (" + b + ")";
    channels[k] = static_cast<int>(m);
    for (std::size_t j = 0; j < c.channels[k].muscles.size(); ++j) muscles[first[k] + j] = static_cast<int>(first[m] + j);
  }
  return "";
}

// Compares one case's solutions at (pitch, +roll) and (pitch, -roll); narrows the moment signs.
std::string compare_mirrored(const Model& model, const Case& c, const std::vector<int>& channels, const PostureSolution& plus,
                             const PostureSolution& minus, std::vector<int>& dof_allowed, std::vector<int>& axis_allowed) {
  for (Eigen::Index j = 0; j < plus.required_moment.size(); ++j)
    narrow_sign(dof_allowed[static_cast<std::size_t>(j)], plus.required_moment[j], minus.required_moment[j]);
  if (plus.feasible != minus.feasible) return "held on one side only";
  if (!plus.feasible) return "";
  if (!close_enough(plus.objective, minus.objective)) return "objective";
  if (!close_enough(plus.max_load, minus.max_load)) return "maximum hand load";
  for (std::size_t k = 0; k < channels.size(); ++k)
    if (!close_enough(plus.excitation[static_cast<Eigen::Index>(k)], minus.excitation[channels[k]]))
      return "excitation of " + c.channels[k].name;
  for (std::size_t k = 0; k < channels.size(); ++k)
    for (std::size_t j = 0; j < c.channels[k].muscles.size(); ++j) {
      const int a = c.channels[k].muscles[j], b = c.channels[static_cast<std::size_t>(channels[k])].muscles[j];
      if (!close_enough(plus.force[a], minus.force[b])) return "force of " + model.muscles[static_cast<std::size_t>(a)].name;
    }
  for (Eigen::Index l = 0; l < plus.constraint_moment.rows(); ++l)
    for (Eigen::Index a = 0; a < plus.constraint_moment.cols(); ++a)
      narrow_sign(axis_allowed[static_cast<std::size_t>(a)], plus.constraint_moment(l, a), minus.constraint_moment(l, a));
  return "";
}

}  // namespace

MirrorSymmetry check_mirror_symmetry(const Model& model, const StudyPlan& plan) {
  const StudyResult& h = plan.header;
  MirrorSymmetry out;
  if (h.study.sides.size() != 2) {
    out.reason = "the study has " + std::to_string(h.study.sides.size()) + " side(s), not two";
    return out;
  }
  out.channel_mirror.resize(h.cases.size());
  out.muscle_mirror.resize(h.cases.size());
  for (std::size_t c = 0; c < h.cases.size(); ++c)
    if (std::string why = pair_sides(h.study, h.cases[c].c, out.channel_mirror[c], out.muscle_mirror[c]); !why.empty()) {
      out.reason = why;
      return out;
    }
  const auto samples = sample_postures(h);
  if (samples.empty()) {
    out.reason = "the grid has no roll but 0 to mirror";
    return out;
  }
  std::vector<int> dof_allowed(h.dof_names.size(), 3), axis_allowed(3, 3);
  SeatedWorkspace ws(model);
  for (const auto& [pitch, roll] : samples) {
    std::ostringstream at;
    at << "at pitch " << pitch << " deg, roll " << roll << " and " << -roll << " deg";
    try {
      for (std::size_t c = 0; c < h.cases.size(); ++c) {
        const Case& cs = h.cases[c].c;
        const PostureSolution plus = solve_posture(model, plan.setup, cs, pitch * kDeg, roll * kDeg, ws);
        const PostureSolution minus = solve_posture(model, plan.setup, cs, pitch * kDeg, -roll * kDeg, ws);
        if (std::string why = compare_mirrored(model, cs, out.channel_mirror[c], plus, minus, dof_allowed, axis_allowed);
            !why.empty()) {
          out.reason = "case " + std::to_string(cs.id) + " " + at.str() + ": " + why + " differs";
          return out;
        }
      }
    } catch (const InputError& e) {
      out.reason = at.str() + ": " + e.what();
      return out;
    }
  }
  for (std::size_t j = 0; j < dof_allowed.size(); ++j)
    if (!dof_allowed[j]) {
      out.reason = "the required moment about " + h.dof_names[j] + " neither keeps nor changes sign when mirrored";
      return out;
    }
  if (std::find(axis_allowed.begin(), axis_allowed.end(), 0) != axis_allowed.end()) {
    out.reason = "the lumbar constraint moments neither keep nor change sign when mirrored";
    return out;
  }
  for (int a : dof_allowed) out.dof_sign.push_back(chosen_sign(a));
  for (int a : axis_allowed) out.constraint_axis_sign.push_back(chosen_sign(a));
  out.symmetric = true;
  return out;
}

}  // namespace trunkfes
