#include <trunkfes/study/study_settings.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

namespace {
// Glob match with "*" (any run of characters).
bool matches(const std::string& pattern, const std::string& name) {
  std::size_t p = 0, n = 0, star = std::string::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (p < pattern.size() && pattern[p] == name[n]) {
      ++p;
      ++n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}
}  // namespace

std::vector<double> GridAxis::values_deg() const {
  std::vector<double> v;
  // The study file allows at most 100000 values an axis; an axis built in code is held to it too
  // (a count past a long's range would be undefined).
  const double count = std::floor((to_deg - from_deg) / step_deg + 1e-9);
  if (!(step_deg > 0) || !std::isfinite(from_deg) || !std::isfinite(count) || count > 100000)
    throw InputError("grid axis from " + std::to_string(from_deg) + " to " + std::to_string(to_deg) + " step " +
                     std::to_string(step_deg) + " deg: needs a positive step and at most 100000 values");
  const long n = std::lround(count);
  for (long i = 0; i <= n; ++i) v.push_back(from_deg + step_deg * static_cast<double>(i));
  return v;
}

std::vector<int> segment_muscles(const Model& model, const StudySettings& study, const std::string& seg,
                                 const std::string& side) {
  std::vector<int> out;
  for (std::string entry : study.segments.at(seg)) {
    for (auto pos = entry.find("{side}"); pos != std::string::npos; pos = entry.find("{side}")) entry.replace(pos, 6, side);
    std::size_t hits = 0;
    if (entry.find('*') == std::string::npos) {
      const int m = model.find_muscle(entry);
      if (m >= 0) {
        out.push_back(m);
        hits = 1;
      }
    } else {
      for (std::size_t m = 0; m < model.muscles.size(); ++m)
        if (matches(entry, model.muscles[m].name)) {
          out.push_back(static_cast<int>(m));
          ++hits;
        }
    }
    if (hits == 0)
      throw InputError(study.file + ": segment '" + seg + "': the model has no muscle " +
                       (entry.find('*') == std::string::npos ? "'" : "matching '") + entry + "'");
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string channel_name(const std::vector<std::string>& segments, const std::string& side) {
  std::string name;
  for (std::size_t i = 0; i < segments.size(); ++i) name += (i ? "+" : "") + segments[i];
  return name + "_" + side;
}

Case build_case(const Model& model, const StudySettings& study, const CaseDefinition& def) {
  Case c;
  c.id = def.id;
  c.name = def.name;
  std::vector<int> owner(model.muscles.size(), -1);
  for (const std::string& side : study.sides)
    for (const auto& segs : def.channels) {
      Channel ch;
      ch.name = channel_name(segs, side);
      for (const auto& seg : segs)
        for (int m : segment_muscles(model, study, seg, side)) {
          if (owner[m] >= 0)
            throw InputError(study.file + ": case " + std::to_string(def.id) + ": muscle '" + model.muscles[m].name +
                             "' is in two channels (" +
                             (owner[m] < static_cast<int>(c.channels.size()) ? c.channels[owner[m]].name : ch.name) + ", " +
                             ch.name + "): check the segments' patterns");
          // A muscle the model cannot make act would give an answer without a word: refused.
          if (const auto why = muscle_degeneracies(model, model.muscles[m]); !why.empty())
            throw InputError(study.file + ": case " + std::to_string(def.id) + ", channel " + ch.name + ": muscle '" +
                             model.muscles[m].name + "' of " + model.source_file + " cannot be used: " + why.front());
          owner[m] = static_cast<int>(c.channels.size());
          ch.muscles.push_back(m);
        }
      c.channels.push_back(ch);
    }
  return c;
}

void apply_strength_profile(Model& model, const StudySettings& study) {
  for (const SegmentStrengthChange& change : strength_profile_changes(study.subject.strength_profile))
    for (const std::string& segment : change.segments) {
      if (!study.segments.count(segment)) continue;
      for (const std::string& side : study.sides)
        for (int m : segment_muscles(model, study, segment, side)) {
          Muscle& mu = model.muscles[static_cast<std::size_t>(m)];
          mu.max_isometric_force *= change.force_scale;
          mu.tendon_slack_length += change.tendon_slack_change_m;
        }
    }
}

SeatedSetup make_study_setup(const Model& model, const StudySettings& study) {
  try {
    SeatedSetup setup = make_seated_setup(model, study.seated, study.subject);
    setup.criterion = study.criterion;
    return setup;
  } catch (const InputError& e) {
    throw InputError(study.file + ": [seated]: " + e.what());
  }
}

const CaseDefinition& find_case(const StudySettings& study, int id) {
  for (const auto& c : study.cases)
    if (c.id == id) return c;
  throw InputError(study.file + ": no case with id " + std::to_string(id));
}

std::size_t channels_per_side(const Case& c, const StudySettings& study) {
  return study.sides.empty() ? c.channels.size() : c.channels.size() / study.sides.size();
}

std::string channel_set_label(const Case& c, const StudySettings& study) {
  const std::size_t n = channels_per_side(c, study);
  if (n > 6) return std::to_string(n) + " channels per side";
  const std::string suffix = study.sides.empty() ? "" : "_" + study.sides.front();
  std::string label;
  for (std::size_t k = 0; k < n; ++k) {
    std::string name = c.channels[k].name;
    if (!suffix.empty() && name.size() > suffix.size() && name.ends_with(suffix)) name.resize(name.size() - suffix.size());
    label += (k ? ", " : "") + name;
  }
  return label;
}

std::vector<int> parse_case_list(const std::string& list, const StudySettings& study) {
  std::vector<int> ids;
  std::stringstream in(list);
  auto number = [&](const std::string& text) {
    std::size_t used = 0;
    const int v = std::stoi(text, &used);
    if (used != text.size()) throw InputError(text);
    return v;
  };
  for (std::string item; std::getline(in, item, ',');) {
    const auto dash = item.find('-', 1);
    try {
      if (dash == std::string::npos) {
        ids.push_back(number(item));
      } else {
        const int a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
        if (b < a) throw InputError(item);
        for (int i = a; i <= b; ++i) ids.push_back(i);
      }
    } catch (const std::exception&) {
      throw InputError("expected case ids like 1,8,12-16");
    }
  }
  std::string known;
  for (const auto& c : study.cases) known += (known.empty() ? "" : ",") + std::to_string(c.id);
  for (auto i = ids.begin(); i != ids.end(); ++i) {
    if (std::find(ids.begin(), i, *i) != i) throw InputError("case " + std::to_string(*i) + " is listed twice");
    if (std::none_of(study.cases.begin(), study.cases.end(), [&](const auto& c) { return c.id == *i; }))
      throw InputError(study.file + " has no case " + std::to_string(*i) + " (its cases: " + known + ")");
  }
  return ids;
}

}  // namespace trunkfes
