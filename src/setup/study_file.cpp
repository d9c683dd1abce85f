#include <trunkfes/setup/study_file.hpp>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <trunkfes/model/error.hpp>
#include "toml_reader.hpp"

namespace trunkfes {
namespace {

using study_toml::Reader;

// A recruitment criterion's name at `n` (key: what the message calls it).
RecruitmentCriterion criterion_named(const Reader& R, const toml::node* n, const std::string& key) {
  const auto name = n->value<std::string>();
  const auto* at = name ? std::find(std::begin(kRecruitmentCriterionNames), std::end(kRecruitmentCriterionNames), *name)
                        : std::end(kRecruitmentCriterionNames);
  if (at == std::end(kRecruitmentCriterionNames))
    R.fail(n, key,
           (name ? "unknown criterion '" + *name + "'" : std::string("expected a string")) +
               " (expected sum_of_squares, sum_of_cubes or min_max)");
  return static_cast<RecruitmentCriterion>(at - std::begin(kRecruitmentCriterionNames));
}

// [study]: name, model (relative to the study file), sides, recruitment criterion.
void read_study_section(const Reader& R, const toml::table& doc, const std::string& path, StudyDefinition& s) {
  const toml::table& study = R.table(doc, "study", "");
  R.known_keys(study, "study", {"name", "model", "sides", "criterion"});
  s.name = R.name(study, "name", "study.", "study");
  if (const toml::node* c = study.get("criterion")) s.criterion = criterion_named(R, c, "study.criterion");
  if (study.get("sides")) {
    s.sides = R.strings(study.get("sides"), "study.sides");
    if (s.sides.empty()) R.fail(study.get("sides"), "study.sides", "needs at least one side");
  }
  const std::filesystem::path model = R.string(study, "model", "study.");
  s.model_path =
      model.is_absolute() ? model.string() : (std::filesystem::path(path).parent_path() / model).lexically_normal().string();
}

// [subject]: strength, passive hip model, the seated joint angles, the pelvic-lumbar rhythm and tilt.
void read_subject(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  SeatedConfigurationSettings& cfg = s.seated.configuration;
  const toml::table& subj = R.table(doc, "subject", "");
  R.known_keys(subj, "subject",
               {"stimulated_force_factor", "hip_passive", "femur_angle_deg", "knee_flexion_deg", "lumbar_to_pelvic_ratio",
                "seated_pelvic_tilt_deg", "strength"});
  s.subject.stimulated_force_factor = R.number(subj, "stimulated_force_factor", "subject.", 0.5);
  if (!(s.subject.stimulated_force_factor > 0 && s.subject.stimulated_force_factor <= 1))
    R.fail(subj.get("stimulated_force_factor"), "subject.stimulated_force_factor", "must be in (0, 1]");
  try {
    s.subject.strength_profile = strength_profile_by_name(R.string(subj, "strength", "subject.", std::string("seed")));
  } catch (const InputError& e) {
    R.fail(subj.get("strength"), "subject.strength", e.what());
  }
  s.hip_passive = R.string(subj, "hip_passive", "subject.", std::string("sci"));
  try {
    s.subject.hip = hip_passive_by_name(s.hip_passive);
  } catch (const InputError& e) {
    R.fail(subj.get("hip_passive"), "subject.hip_passive", e.what());
  }
  s.subject.femur_angle_rad = R.number(subj, "femur_angle_deg", "subject.", 64.0) * kDeg;
  s.subject.knee_flexion_rad = R.number(subj, "knee_flexion_deg", "subject.", 64.0) * kDeg;
  cfg.lumbar_to_pelvic_ratio = R.number(subj, "lumbar_to_pelvic_ratio", "subject.", 2.22);
  if (!(cfg.lumbar_to_pelvic_ratio >= 0))
    R.fail(subj.get("lumbar_to_pelvic_ratio"), "subject.lumbar_to_pelvic_ratio", "must be >= 0");
  const double tilt_deg = R.number(subj, "seated_pelvic_tilt_deg", "subject.", 0.0);
  if (!(tilt_deg > -90 && tilt_deg < 90))
    R.fail(subj.get("seated_pelvic_tilt_deg"), "subject.seated_pelvic_tilt_deg", "must be between -90 and 90 degrees");
  cfg.pelvic_tilt = tilt_deg * kDeg;
}

// One [[seated.equilibrium]] table; `earlier` are the DOFs read before it (names must differ).
SeatedSetupSettings::Dof read_equilibrium_dof(const Reader& R, const toml::table& t,
                                              const std::vector<SeatedSetupSettings::Dof>& earlier) {
  R.known_keys(t, "seated.equilibrium", {"name", "direction", "passive", "hip_flexion", "knee_flexion"});
  SeatedSetupSettings::Dof d;
  d.name = R.string(t, "name", "seated.equilibrium.");
  const std::string k = "seated.equilibrium '" + d.name + "'";
  d.direction = R.weights(t.get("direction"), k + ".direction", false);
  if (d.direction.empty()) R.fail(&t, k + ".direction", "empty");
  d.passive = R.string(t, "passive", "seated.equilibrium.", std::string("none"));
  try {
    (void)passive_model_by_name(d.passive);
  } catch (const InputError& e) {
    R.fail(t.get("passive"), k + ".passive", e.what());
  }
  d.hip_flexion = R.weights(t.get("hip_flexion"), k + ".hip_flexion");
  d.knee_flexion = R.weights(t.get("knee_flexion"), k + ".knee_flexion");
  if (d.passive == "hip" && d.hip_flexion.empty())
    R.fail(&t, k + ".hip_flexion", "the hip passive model needs the hip flexion angle");
  for (const auto& o : earlier)
    if (o.name == d.name) R.fail(&t, k, "duplicate equilibrium DOF name");
  return d;
}

// [seated]: the seat, how postures map to coordinates, the hand load points, the equilibrium DOFs.
void read_seated(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  SeatedConfigurationSettings& cfg = s.seated.configuration;
  const toml::table& seat = R.table(doc, "seated", "");
  R.known_keys(seat, "seated",
               {"seat_body", "others", "femur_angle", "knee_flexion", "fixed_deg", "fixed_m", "hand_load_points", "pelvic_pitch",
                "lumbar_pitch", "trunk_roll", "axial_twist", "equilibrium"});
  s.seated.seat_body = R.string(seat, "seat_body", "seated.", std::string("ground"));
  const std::string others = R.string(seat, "others", "seated.", std::string("default"));
  if (others != "default" && others != "zero") R.fail(seat.get("others"), "seated.others", "expected \"default\" or \"zero\"");
  cfg.others_at_default = others == "default";
  cfg.femur_angle = R.weights(seat.get("femur_angle"), "seated.femur_angle");
  cfg.knee_flexion = R.weights(seat.get("knee_flexion"), "seated.knee_flexion");
  cfg.fixed_deg = R.weights(seat.get("fixed_deg"), "seated.fixed_deg");
  cfg.fixed_m = R.weights(seat.get("fixed_m"), "seated.fixed_m");
  if (seat.get("hand_load_points"))
    s.seated.hand_load_points = R.strings(seat.get("hand_load_points"), "seated.hand_load_points");
  cfg.pelvic_pitch = R.angle(seat, "pelvic_pitch", true);
  cfg.lumbar_pitch = R.angle(seat, "lumbar_pitch", true);
  cfg.trunk_roll = R.angle(seat, "trunk_roll", true);
  cfg.axial_twist = R.angle(seat, "axial_twist", false);
  const toml::node* eq = seat.get("equilibrium");
  if (!eq || !eq->is_array_of_tables()) R.fail(eq ? eq : &seat, "seated.equilibrium", "expected [[seated.equilibrium]] tables");
  for (const auto& en : *eq->as_array())
    s.seated.equilibrium.push_back(read_equilibrium_dof(R, *en.as_table(), s.seated.equilibrium));
  if (s.seated.equilibrium.empty()) R.fail(eq, "seated.equilibrium", "no equilibrium DOFs");
}

// [grid] and [segments].
void read_grid_and_segments(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::table& grid = R.table(doc, "grid", "");
  R.known_keys(grid, "grid", {"pitch_deg", "roll_deg"});
  s.pitch = R.axis(grid, "pitch_deg");
  s.roll = R.axis(grid, "roll_deg");

  const toml::table& seg = R.table(doc, "segments", "");
  for (const auto& [k, v] : seg) {
    s.segments[std::string(k.str())] = R.strings(&v, "segments." + std::string(k.str()));
    s.segment_order.push_back(std::string(k.str()));
  }
  if (s.segments.empty()) R.fail(&seg, "segments", "no segments defined");
}

// [[case]]: ids unique and positive, channels of known segments.
void read_cases(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* cases = doc.get("case");
  if (!cases || !cases->is_array_of_tables()) R.fail(cases ? cases : &doc, "case", "expected [[case]] tables");
  std::set<int> ids;
  for (const auto& cn : *cases->as_array()) {
    const toml::table& t = *cn.as_table();
    R.known_keys(t, "case", {"id", "name", "channels"});
    CaseDefinition c;
    const auto id = t.get("id") ? t.get("id")->value<int64_t>() : std::nullopt;
    if (!id || *id <= 0) R.fail(t.get("id") ? t.get("id") : &t, "case.id", "expected a positive integer");
    c.id = static_cast<int>(*id);
    if (!ids.insert(c.id).second) R.fail(t.get("id"), "case.id", "duplicate case id " + std::to_string(c.id));
    c.name = R.string(t, "name", "case.", std::string());
    const toml::node* ch = t.get("channels");
    if (!ch || !ch->is_array()) R.fail(ch ? ch : &t, "case.channels", "expected an array of arrays of segment names");
    for (const auto& e : *ch->as_array()) {
      const auto names = R.strings(&e, "case " + std::to_string(c.id) + " channels");
      if (names.empty()) R.fail(&e, "case " + std::to_string(c.id) + " channels", "empty channel");
      for (const auto& n : names)
        if (!s.segments.count(n)) R.fail(&e, "case " + std::to_string(c.id) + " channels", "unknown segment '" + n + "'");
      c.channels.push_back(names);
    }
    if (c.channels.empty()) R.fail(ch, "case " + std::to_string(c.id) + " channels", "a case needs at least one channel");
    s.cases.push_back(c);
  }
}

// Case ids of this study, as an array (outputs.excitation_maps, outputs.hand_force).
std::vector<int> case_ids(const Reader& R, const toml::node* e, const std::string& key, const StudyDefinition& s) {
  if (!e->is_array()) R.fail(e, key, "expected an array of case ids");
  std::vector<int> ids;
  for (const auto& id : *e->as_array()) {
    const auto v = id.value<int64_t>();
    if (!v || std::none_of(s.cases.begin(), s.cases.end(), [&](const CaseDefinition& c) { return c.id == *v; }))
      R.fail(&id, key, "not a case id of this study");
    ids.push_back(static_cast<int>(*v));
  }
  return ids;
}

// outputs.hand_force_postures: [[pitch_deg, roll_deg], ...], finite numbers.
std::vector<std::pair<double, double>> posture_list(const Reader& R, const toml::node* e, const std::string& key) {
  const char* expected = "expected an array of [trunk pitch, trunk roll] pairs (deg)";
  if (!e->is_array()) R.fail(e, key, expected);
  std::vector<std::pair<double, double>> out;
  for (const auto& p : *e->as_array()) {
    const toml::array* a = p.as_array();
    if (!a || a->size() != 2) R.fail(&p, key, expected);
    const auto pitch = (*a)[0].value<double>(), roll = (*a)[1].value<double>();
    if (!pitch || !roll) R.fail(&p, key, expected);
    if (!std::isfinite(*pitch) || !std::isfinite(*roll)) R.fail(&p, key, "posture angles must be finite numbers (deg)");
    out.emplace_back(*pitch, *roll);
  }
  return out;
}

// [outputs]: figures on or off, the cases whose excitation maps are drawn (ids of read cases), the
// criteria those cases are also solved under, the cases whose hand-force polytopes are mapped.
void read_outputs(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  if (const toml::node* out = doc.get("outputs")) {
    if (!out->is_table()) R.fail(out, "outputs", "expected a table");
    const toml::table& t = *out->as_table();
    R.known_keys(t, "outputs", {"excitation_maps", "figures", "compare_criteria", "hand_force", "hand_force_postures"});
    if (const toml::node* c = t.get("compare_criteria")) {
      if (!c->is_array()) R.fail(c, "outputs.compare_criteria", "expected an array of criterion names");
      for (const auto& n : *c->as_array()) {
        const RecruitmentCriterion k = criterion_named(R, &n, "outputs.compare_criteria");
        if (std::find(s.compare_criteria.begin(), s.compare_criteria.end(), k) != s.compare_criteria.end())
          R.fail(&n, "outputs.compare_criteria", "a criterion listed twice");
        s.compare_criteria.push_back(k);
      }
    }
    if (const toml::node* f = t.get("figures")) {
      if (!f->is_boolean()) R.fail(f, "outputs.figures", "expected true or false");
      s.figures = *f->value<bool>();
    }
    if (const toml::node* e = t.get("excitation_maps")) s.excitation_map_cases = case_ids(R, e, "outputs.excitation_maps", s);
    if (const toml::node* e = t.get("hand_force")) s.hand_force_cases = case_ids(R, e, "outputs.hand_force", s);
    if (const toml::node* e = t.get("hand_force_postures"))
      s.hand_force_postures_deg = posture_list(R, e, "outputs.hand_force_postures");
  }
}

// A channel list of [select] (candidates, required, excluded): arrays of known segment names.
std::vector<std::vector<std::string>> select_channels(const Reader& R, const toml::node* n, const std::string& key,
                                                      const StudyDefinition& s) {
  if (!n->is_array()) R.fail(n, key, "expected an array of channels, each an array of segment names");
  // An empty candidate list would silently mean the default: it is left out for that.
  if (key == "select.candidates" && n->as_array()->empty())
    R.fail(n, key, "an empty list: leave the key out for the default (every channel of the cases and every segment alone)");
  std::vector<std::vector<std::string>> out;
  for (const auto& e : *n->as_array()) {
    auto names = R.strings(&e, key);
    if (names.empty()) R.fail(&e, key, "empty channel");
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!s.segments.count(names[i])) R.fail(&e, key, "unknown segment '" + names[i] + "'");
      if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) !=
          names.begin() + static_cast<std::ptrdiff_t>(i))
        R.fail(&e, key, "segment '" + names[i] + "' is twice in one channel");
    }
    out.push_back(std::move(names));
  }
  return out;
}

SelectScore select_score(const Reader& R, const toml::node* n, const std::string& key, const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kSelectScoreNames[i]) return static_cast<SelectScore>(i);
  R.fail(n, key, "unknown score '" + name + "' (feasible, flexion, extension, lateral_bend, load_at_nominal, robust_feasible)");
}

// [select] objective: "feasible" (a score), { weights = { score = w, ... } } or
// { lexicographic = ["score", ...] }.
void read_select_objective(const Reader& R, const toml::node* n, SelectSettings& d) {
  const std::string key = "select.objective";
  if (const auto name = n->value<std::string>()) {
    d.weights = {{select_score(R, n, key, *name), 1.0}};
    return;
  }
  if (!n->is_table()) R.fail(n, key, "expected a score name, { weights = {...} } or { lexicographic = [...] }");
  const toml::table& t = *n->as_table();
  R.known_keys(t, key, {"weights", "lexicographic"});
  if ((t.get("weights") != nullptr) == (t.get("lexicographic") != nullptr))
    R.fail(n, key, "give either weights or lexicographic");
  if (const toml::node* w = t.get("weights")) {
    if (!w->is_table() || w->as_table()->empty()) R.fail(w, key + ".weights", "expected { score = weight, ... }");
    d.weights.clear();
    for (const auto& [name, value] : *w->as_table()) {
      const auto v = value.value<double>();
      // Only the weights' ratios matter; a bound keeps the weighted sum far from overflowing to inf
      // (which would tie sets that differ).
      if (!v || !(*v >= 0) || !(*v <= 1e12))
        R.fail(&value, key + ".weights", "a weight is a number from 0 to 1e12 (only their ratios matter)");
      d.weights.emplace_back(select_score(R, &value, key + ".weights", std::string(name.str())), *v);
    }
    if (std::all_of(d.weights.begin(), d.weights.end(), [](const auto& w) { return w.second == 0.0; }))
      R.fail(w, key + ".weights", "every weight is 0: nothing would rank the sets");
  } else {
    for (const auto& name : R.strings(t.get("lexicographic"), key + ".lexicographic"))
      d.lexicographic.push_back(select_score(R, t.get("lexicographic"), key + ".lexicographic", name));
    if (d.lexicographic.empty()) R.fail(t.get("lexicographic"), key + ".lexicographic", "needs at least one score");
  }
}

// [select]: the channel-set search (trunkfes select).
void read_select(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* node = doc.get("select");
  if (!node) return;
  if (!node->is_table()) R.fail(node, "select", "expected a table");
  const toml::table& t = *node->as_table();
  R.known_keys(t, "select",
               {"candidates", "channels_per_side", "symmetric", "required", "excluded", "objective", "top", "robust_samples"});
  SelectSettings& d = s.select;
  d.present = true;
  if (const toml::node* c = t.get("candidates")) d.candidates = select_channels(R, c, "select.candidates", s);
  if (const toml::node* r = t.get("required")) d.required = select_channels(R, r, "select.required", s);
  if (const toml::node* e = t.get("excluded")) d.excluded = select_channels(R, e, "select.excluded", s);
  if (const toml::node* k = t.get("channels_per_side")) {
    if (const auto v = k->value<int64_t>()) {
      d.min_per_side = d.max_per_side = static_cast<int>(std::clamp<int64_t>(*v, -1, 1000));
    } else if (const auto text = k->value<std::string>()) {
      int a = 0, b = 0;
      char tail = 0;
      if (std::sscanf(text->c_str(), "%d..%d%c", &a, &b, &tail) != 2)
        R.fail(k, "select.channels_per_side", "expected N or \"A..B\"");
      d.min_per_side = a;
      d.max_per_side = b;
    } else {
      R.fail(k, "select.channels_per_side", "expected N or \"A..B\"");
    }
    if (d.min_per_side < 1 || d.max_per_side < d.min_per_side || d.max_per_side > 64)
      R.fail(k, "select.channels_per_side", "needs 1 <= A <= B <= 64");
  }
  if (const toml::node* y = t.get("symmetric")) {
    if (!y->is_boolean()) R.fail(y, "select.symmetric", "expected true or false");
    d.symmetric = *y->value<bool>();
  }
  if (const toml::node* o = t.get("objective")) read_select_objective(R, o, d);
  if (const toml::node* n = t.get("top")) {
    const auto v = n->value<int64_t>();
    if (!v || *v < 1 || *v > 1000000) R.fail(n, "select.top", "expected a whole number from 1 to 1000000");
    d.top = static_cast<int>(*v);
  }
  if (const toml::node* n = t.get("robust_samples")) {
    const auto v = n->value<int64_t>();
    if (!v || *v < 0 || *v > 100000) R.fail(n, "select.robust_samples", "expected a whole number from 0 to 100000");
    d.robust_samples = static_cast<long>(*v);
  }
}

// One [[robustness.parameter]] table.
UncertainParameter read_uncertain_parameter(const Reader& R, const toml::table& t, const StudyDefinition& s, std::size_t index) {
  const std::string key = "robustness.parameter " + std::to_string(index + 1);
  R.known_keys(t, key, {"name", "kind", "segments", "bodies", "range", "distribution", "mean", "sd", "per", "axis"});
  UncertainParameter p;
  const std::string kind = R.string(t, "kind", key + ".");
  const auto* k =
      std::find_if(std::begin(kUncertainKindNames), std::end(kUncertainKindNames), [&](const char* n) { return kind == n; });
  if (k == std::end(kUncertainKindNames))
    R.fail(t.get("kind"), key + ".kind",
           "unknown kind '" + kind + "' (expected strength, moment_arm, mass, mass_center_height or hand_load_position)");
  p.kind = static_cast<UncertainKind>(k - std::begin(kUncertainKindNames));
  p.name = R.string(t, "name", key + ".", kind);
  const bool muscles = p.kind == UncertainKind::Strength || p.kind == UncertainKind::MomentArm;
  const bool bodies = p.kind == UncertainKind::Mass || p.kind == UncertainKind::MassCenterHeight;
  if (const toml::node* n = t.get("segments")) {
    if (!muscles) R.fail(n, key + ".segments", "only strength and moment_arm parameters name segments");
    p.segments = R.strings(n, key + ".segments");
    for (const auto& name : p.segments)
      if (!s.segments.count(name)) R.fail(n, key + ".segments", "unknown segment '" + name + "'");
  }
  if (const toml::node* n = t.get("bodies")) {
    if (!bodies) R.fail(n, key + ".bodies", "only mass and mass_center_height parameters name bodies");
    p.bodies = R.strings(n, key + ".bodies");
  }
  const toml::node* range = t.get("range");
  const toml::array* a = range ? range->as_array() : nullptr;
  const auto lo = a && a->size() == 2 ? (*a)[0].value<double>() : std::nullopt;
  const auto hi = a && a->size() == 2 ? (*a)[1].value<double>() : std::nullopt;
  if (!lo || !hi || !std::isfinite(*lo) || !std::isfinite(*hi) || *hi < *lo)
    R.fail(range ? range : &t, key + ".range", "expected [low, high], finite numbers with low <= high");
  p.low = *lo;
  p.high = *hi;
  if ((muscles || p.kind == UncertainKind::Mass) && p.low <= 0)
    R.fail(range, key + ".range", "a strength or scale must be positive");
  if (p.kind == UncertainKind::Strength && p.high > 1) R.fail(range, key + ".range", "a strength is a share of Fmax, at most 1");
  const std::string dist = R.string(t, "distribution", key + ".", std::string("uniform"));
  if (dist == "normal") {
    p.distribution = Distribution::Normal;
  } else if (dist != "uniform") {
    R.fail(t.get("distribution"), key + ".distribution", "expected uniform or normal");
  }
  p.mean = R.number(t, "mean", key + ".", 0.5 * (p.low + p.high));
  p.sd = R.number(t, "sd", key + ".", 0.25 * (p.high - p.low));
  if (p.distribution == Distribution::Normal && (p.sd < 0 || p.mean < p.low || p.mean > p.high))
    R.fail(&t, key, "a normal distribution needs sd >= 0 and its mean inside the range");
  const std::string per = R.string(t, "per", key + ".", std::string("all"));
  if ((per == "muscle" && muscles) || (per == "body" && bodies)) {
    p.per = DrawPer::Each;
  } else if (per == "segment" && muscles) {
    p.per = DrawPer::Segment;
  } else if (per == "channel" && muscles) {
    p.per = DrawPer::Channel;
  } else if (per != "all") {
    R.fail(t.get("per"), key + ".per",
           std::string("expected ") + (muscles  ? "muscle, segment, channel or all"
                                       : bodies ? "body or all"
                                                : "all"));
  }
  const std::string axis = R.string(t, "axis", key + ".", std::string("x"));
  if (t.get("axis") && p.kind != UncertainKind::HandLoadPosition)
    R.fail(t.get("axis"), key + ".axis", "only a hand_load_position parameter has an axis");
  if (axis != "x" && axis != "y" && axis != "z") R.fail(t.get("axis"), key + ".axis", "expected x, y or z");
  p.axis = axis[0] - 'x';
  return p;
}

void read_robustness(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* node = doc.get("robustness");
  if (!node) return;
  if (!node->is_table()) R.fail(node, "robustness", "expected a table");
  const toml::table& t = *node->as_table();
  R.known_keys(t, "robustness", {"samples", "seed", "cases", "probability", "parameter"});
  RobustnessSettings& d = s.robustness;
  d.present = true;
  if (const toml::node* n = t.get("samples")) {
    const auto v = n->value<int64_t>();
    if (!v || *v < 1 || *v > 10000000) R.fail(n, "robustness.samples", "expected a whole number from 1 to 10000000");
    d.samples = static_cast<long>(*v);
  }
  if (const toml::node* n = t.get("seed")) {
    const auto v = n->value<int64_t>();
    if (!v || *v < 0) R.fail(n, "robustness.seed", "expected a whole number >= 0");
    d.seed = static_cast<std::uint64_t>(*v);
  }
  if (const toml::node* n = t.get("cases")) {
    d.cases = case_ids(R, n, "robustness.cases", s);
    if (d.cases.empty())
      R.fail(n, "robustness.cases", "an empty list: leave the key out for the default (the excitation-map cases)");
  }
  d.probability = R.number(t, "probability", "robustness.", 0.9);
  if (!(d.probability > 0 && d.probability <= 1)) R.fail(t.get("probability"), "robustness.probability", "expected 0 < p <= 1");
  const toml::node* params = t.get("parameter");
  if (!params || !params->is_array_of_tables())
    R.fail(params ? params : node, "robustness.parameter", "expected [[robustness.parameter]] tables");
  std::size_t i = 0;
  for (const auto& p : *params->as_array()) d.parameters.push_back(read_uncertain_parameter(R, *p.as_table(), s, i++));
}

// The curve's keys of a [controller] or [[controller.channel]] table, over `base`.
RecruitmentCurve read_recruitment_curve(const Reader& R, const toml::table& t, const std::string& key, RecruitmentCurve base) {
  const std::string shape = R.string(t, "shape", key + ".", kRecruitmentShapeNames[static_cast<int>(base.shape)]);
  if (shape == "linear") {
    base.shape = RecruitmentShape::Linear;
  } else if (shape == "smooth") {
    base.shape = RecruitmentShape::Smooth;
  } else {
    R.fail(t.get("shape"), key + ".shape", "expected linear or smooth");
  }
  base.threshold_us = R.number(t, "threshold_us", key + ".", base.threshold_us);
  base.saturation_us = R.number(t, "saturation_us", key + ".", base.saturation_us);
  if (!(base.threshold_us >= 0 && base.saturation_us > base.threshold_us && base.saturation_us <= 1e5))
    R.fail(&t, key, "expected 0 <= threshold_us < saturation_us <= 100000");
  return base;
}

// Every channel name the cases give ("ES_r", "EO+IO_l"), as build_case names them.
std::set<std::string> case_channel_names(const StudyDefinition& s) {
  std::set<std::string> names;
  for (const CaseDefinition& c : s.cases)
    for (const auto& segs : c.channels)
      for (const std::string& side : s.sides) names.insert(channel_name(segs, side));
  return names;
}

void read_controller(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* node = doc.get("controller");
  if (!node) return;
  if (!node->is_table()) R.fail(node, "controller", "expected a table");
  const toml::table& t = *node->as_table();
  R.known_keys(t, "controller", {"shape", "threshold_us", "saturation_us", "channel"});
  ControllerSettings& d = s.controller;
  d.recruitment = read_recruitment_curve(R, t, "controller", d.recruitment);
  const toml::node* channels = t.get("channel");
  if (!channels) return;
  if (!channels->is_array_of_tables()) R.fail(channels, "controller.channel", "expected [[controller.channel]] tables");
  const std::set<std::string> known = case_channel_names(s);
  std::size_t i = 0;
  for (const auto& e : *channels->as_array()) {
    const toml::table& c = *e.as_table();
    const std::string key = "controller.channel " + std::to_string(++i);
    R.known_keys(c, key, {"name", "shape", "threshold_us", "saturation_us"});
    const std::string name = R.string(c, "name", key + ".");
    if (!known.count(name))
      R.fail(c.get("name"), key + ".name",
             "'" + name + "' is no channel of the cases (a channel is its segments joined by '+', then _side: ES_r)");
    for (const auto& [other, curve] : d.channels)
      if (other == name) R.fail(c.get("name"), key + ".name", "channel '" + name + "' is listed twice");
    d.channels.emplace_back(name, read_recruitment_curve(R, c, key, d.recruitment));
  }
}

// One entry of [calibration] targets: { case, quantity, value, tolerance }.
CalibrationTarget read_calibration_target(const Reader& R, const toml::node& n, const std::string& key,
                                          const StudyDefinition& s) {
  if (!n.is_table()) R.fail(&n, key, "expected { case = N, quantity = \"...\", value = X, tolerance = T }");
  const toml::table& t = *n.as_table();
  R.known_keys(t, key, {"case", "quantity", "value", "tolerance"});
  CalibrationTarget c;
  const toml::node* id = t.get("case");
  const auto v = id ? id->value<int64_t>() : std::nullopt;
  if (!v) R.fail(id ? id : &n, key + ".case", "expected a case id");
  c.case_id = static_cast<int>(*v);
  if (std::none_of(s.cases.begin(), s.cases.end(), [&](const CaseDefinition& d) { return d.id == c.case_id; }))
    R.fail(id, key + ".case", "the study has no case " + std::to_string(c.case_id));
  const std::string q = R.string(t, "quantity", key + ".");
  const auto* name = std::find_if(std::begin(kCalibrationQuantityNames), std::end(kCalibrationQuantityNames),
                                  [&](const char* k) { return q == k; });
  if (name == std::end(kCalibrationQuantityNames))
    R.fail(t.get("quantity"), key + ".quantity",
           "expected flexion_deg, extension_deg, lateral_bend_deg, load_at_nominal_n or feasible_percent");
  c.quantity = static_cast<CalibrationQuantity>(name - std::begin(kCalibrationQuantityNames));
  c.value = R.number(t, "value", key + ".");
  c.tolerance = R.number(t, "tolerance", key + ".");
  if (!(c.tolerance > 0)) R.fail(t.get("tolerance"), key + ".tolerance", "must be > 0");
  return c;
}

bool is_calibration_setting(const std::string& name) {
  return std::any_of(std::begin(kCalibrationSettingNames), std::end(kCalibrationSettingNames),
                     [&](const char* k) { return name == k; });
}
constexpr const char* kCalibrationSettingList =
    "expected one of seated_pelvic_tilt_deg, femur_angle_deg, knee_flexion_deg, lumbar_to_pelvic_ratio, "
    "stimulated_force_factor";

// One [[calibration.unknown]] table.
CalibrationUnknown read_calibration_unknown(const Reader& R, const toml::table& t, const std::string& key,
                                            const std::vector<CalibrationUnknown>& earlier) {
  R.known_keys(t, key, {"setting", "from", "to", "step", "sensitivity_delta"});
  CalibrationUnknown u;
  u.setting = R.string(t, "setting", key + ".");
  if (!is_calibration_setting(u.setting)) R.fail(t.get("setting"), key + ".setting", kCalibrationSettingList);
  for (const CalibrationUnknown& o : earlier)
    if (o.setting == u.setting) R.fail(t.get("setting"), key + ".setting", "'" + u.setting + "' is scanned twice");
  u.from = R.number(t, "from", key + ".");
  u.to = R.number(t, "to", key + ".");
  u.step = R.number(t, "step", key + ".");
  if (!(u.step > 0) || u.to < u.from || (u.to - u.from) / u.step > 10000)
    R.fail(&t, key, "expected from <= to and a step > 0 giving at most 10001 values");
  u.sensitivity_delta = R.number(t, "sensitivity_delta", key + ".", u.step);
  if (!(u.sensitivity_delta > 0)) R.fail(t.get("sensitivity_delta"), key + ".sensitivity_delta", "must be > 0");
  return u;
}

// [calibration]: unknowns, targets and confirmed settings.
void read_calibration(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* node = doc.get("calibration");
  if (!node) return;
  if (!node->is_table()) R.fail(node, "calibration", "expected a table");
  const toml::table& t = *node->as_table();
  R.known_keys(t, "calibration", {"unknown", "targets", "confirm"});
  CalibrationSettings& d = s.calibration;
  d.present = true;
  const toml::node* unknowns = t.get("unknown");
  if (!unknowns || !unknowns->is_array_of_tables())
    R.fail(unknowns ? unknowns : node, "calibration.unknown", "expected [[calibration.unknown]] tables");
  std::size_t i = 0;
  for (const auto& u : *unknowns->as_array())
    d.unknowns.push_back(read_calibration_unknown(R, *u.as_table(), "calibration.unknown " + std::to_string(++i), d.unknowns));
  const toml::node* targets = t.get("targets");
  if (!targets || !targets->is_array() || targets->as_array()->empty())
    R.fail(targets ? targets : node, "calibration.targets", "expected an array of { case, quantity, value, tolerance }");
  i = 0;
  for (const auto& e : *targets->as_array())
    d.targets.push_back(read_calibration_target(R, e, "calibration.targets " + std::to_string(++i), s));
  for (const auto& [setting, delta] : R.weights(t.get("confirm"), "calibration.confirm")) {
    if (!is_calibration_setting(setting)) R.fail(t.get("confirm"), "calibration.confirm." + setting, kCalibrationSettingList);
    if (!(delta > 0)) R.fail(t.get("confirm"), "calibration.confirm." + setting, "the change must be > 0");
    for (const CalibrationUnknown& u : d.unknowns)
      if (u.setting == setting) R.fail(t.get("confirm"), "calibration.confirm." + setting, "is also an unknown");
    d.confirm.emplace_back(setting, delta);
  }
}

// [simulation]: the closed loop's controller and the dynamics' settings.
void read_simulation(const Reader& R, const toml::table& doc, StudyDefinition& s) {
  const toml::node* node = doc.get("simulation");
  if (!node) return;
  if (!node->is_table()) R.fail(node, "simulation", "expected a table");
  const toml::table& t = *node->as_table();
  R.known_keys(t, "simulation",
               {"controller_rate_hz", "pitch_frequency_hz", "pitch_damping_ratio", "roll_frequency_hz", "roll_damping_ratio",
                "fall_limit_deg", "dof_damping", "activation_time_ms", "deactivation_time_ms", "coupled_levels"});
  SimulationSettings& d = s.simulation;
  ClosedLoopSettings& c = d.closed_loop;
  const auto positive = [&](const char* key, double fallback, double most) {
    const double v = R.number(t, key, "simulation.", fallback);
    if (!(v > 0 && v <= most))
      R.fail(t.get(key), std::string("simulation.") + key, "expected 0 < value <= " + std::to_string(static_cast<long>(most)));
    return v;
  };
  const auto non_negative = [&](const char* key, double fallback, double most) {
    const double v = R.number(t, key, "simulation.", fallback);
    if (!(v >= 0 && v <= most))
      R.fail(t.get(key), std::string("simulation.") + key, "expected 0 <= value <= " + std::to_string(static_cast<long>(most)));
    return v;
  };
  c.controller_period = 1.0 / positive("controller_rate_hz", 1.0 / c.controller_period, 10000);
  c.gains.pitch_frequency_hz = non_negative("pitch_frequency_hz", c.gains.pitch_frequency_hz, 100);
  c.gains.pitch_damping_ratio = non_negative("pitch_damping_ratio", c.gains.pitch_damping_ratio, 100);
  c.gains.roll_frequency_hz = non_negative("roll_frequency_hz", c.gains.roll_frequency_hz, 100);
  c.gains.roll_damping_ratio = non_negative("roll_damping_ratio", c.gains.roll_damping_ratio, 100);
  c.fall_limit = positive("fall_limit_deg", c.fall_limit * kDegPerRad, 180) * kDeg;
  d.dof_damping = non_negative("dof_damping", d.dof_damping, 1000000);
  d.activation_time = positive("activation_time_ms", d.activation_time * 1000, 10000) / 1000;
  d.deactivation_time = positive("deactivation_time_ms", d.deactivation_time * 1000, 10000) / 1000;
  const std::string levels = R.string(t, "coupled_levels", "simulation.", std::string("tissue"));
  if (levels != "tissue" && levels != "rigid")
    R.fail(t.get("coupled_levels"), "simulation.coupled_levels", "expected tissue or rigid");
  d.rigid_coupled_levels = levels == "rigid";
}

}  // namespace

StudyDefinition read_study_file(const std::string& path) {
  return read_study_string(study_toml::read_toml_file(path, "study file"), path);
}

StudyDefinition read_study_string(const std::string& text, const std::string& path) {
  StudyDefinition s;
  s.file = path;
  const Reader R(path);
  const toml::table doc = study_toml::parse_toml(text, path);
  R.known_keys(doc, "",
               {"study", "subject", "seated", "grid", "segments", "case", "outputs", "select", "robustness", "controller",
                "simulation", "calibration"});
  read_study_section(R, doc, path, s);
  read_subject(R, doc, s);
  read_seated(R, doc, s);
  read_grid_and_segments(R, doc, s);
  read_cases(R, doc, s);
  read_outputs(R, doc, s);
  read_select(R, doc, s);
  read_robustness(R, doc, s);
  read_controller(R, doc, s);
  read_simulation(R, doc, s);
  read_calibration(R, doc, s);
  // The robust score needs samples, and the samples [robustness].
  const SelectSettings& sel = s.select;
  bool robust_objective =
      std::find(sel.lexicographic.begin(), sel.lexicographic.end(), SelectScore::RobustFeasible) != sel.lexicographic.end();
  for (const auto& [score, w] : sel.weights)
    robust_objective |= score == SelectScore::RobustFeasible && sel.lexicographic.empty();
  if (sel.robust_samples > 0 && !s.robustness.present)
    R.fail(doc.get("select"), "select.robust_samples", "needs a [robustness] section (its parameters and seed)");
  if (robust_objective && sel.robust_samples == 0)
    R.fail(doc.get("select"), "select.objective", "robust_feasible needs select.robust_samples > 0");
  return s;
}

}  // namespace trunkfes
