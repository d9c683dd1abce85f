// Scenario files (scenario_file.hpp): a desired-posture trajectory and disturbances, read and checked.
#include <trunkfes/setup/scenario_file.hpp>

#include <cmath>

#include <trunkfes/model/units.hpp>
#include "toml_reader.hpp"

namespace trunkfes {

namespace {

using study_toml::Reader;

// The tables of `key` ([[key]]), each checked for its keys.
const toml::array* tables(const Reader& R, const toml::table& doc, const char* key) {
  const toml::node* n = doc.get(key);
  if (!n) return nullptr;
  if (!n->is_array_of_tables()) R.fail(n, key, std::string("expected [[") + key + "]] tables");
  return n->as_array();
}

std::vector<DisturbancePulse> read_pulses(const Reader& R, const toml::table& doc, const char* key, const char* unit,
                                          double scenario_duration) {
  std::vector<DisturbancePulse> out;
  const toml::array* a = tables(R, doc, key);
  if (!a) return out;
  const std::string u(unit);
  const std::string forward = "forward_" + u, up = "up_" + u, right = "right_" + u;
  std::size_t i = 0;
  for (const auto& e : *a) {
    const toml::table& t = *e.as_table();
    const std::string where = std::string(key) + " " + std::to_string(++i);
    R.known_keys(t, where, {"start_s", "duration_s", forward.c_str(), up.c_str(), right.c_str()});
    DisturbancePulse p;
    p.start = R.number(t, "start_s", where + ".");
    p.duration = R.number(t, "duration_s", where + ".");
    if (p.start < 0 || p.duration < 0) R.fail(&t, where, "start_s and duration_s must be >= 0");
    if (p.start >= scenario_duration) R.fail(t.get("start_s"), where + ".start_s", "at or after duration_s: it would never act");
    p.value = Vec3(R.number(t, forward.c_str(), where + ".", 0.0), R.number(t, up.c_str(), where + ".", 0.0),
                   R.number(t, right.c_str(), where + ".", 0.0));
    if (p.value.cwiseAbs().maxCoeff() > 1e5) R.fail(&t, where, "a component beyond 100000 " + u);
    out.push_back(p);
  }
  return out;
}

}  // namespace

Scenario read_scenario_file(const std::string& path) {
  return read_scenario_string(study_toml::read_toml_file(path, "scenario file"), path);
}

Scenario read_scenario_string(const std::string& text, const std::string& path) {
  const Reader R(path);
  const toml::table doc = study_toml::parse_toml(text, path);
  R.known_keys(doc, "", {"name", "duration_s", "desired", "seat_acceleration", "shoulder_push"});
  Scenario s;
  s.name = R.name(doc, "name", "", "scenario");
  s.duration = R.number(doc, "duration_s", "");
  if (!(s.duration > 0 && s.duration <= 3600)) R.fail(doc.get("duration_s"), "duration_s", "expected 0 < seconds <= 3600");
  const toml::array* desired = tables(R, doc, "desired");
  if (!desired || desired->empty()) R.fail(&doc, "desired", "missing: give at least one [[desired]] waypoint");
  std::size_t i = 0;
  for (const auto& e : *desired) {
    const toml::table& t = *e.as_table();
    const std::string where = "desired " + std::to_string(++i);
    R.known_keys(t, where, {"time_s", "pitch_deg", "roll_deg"});
    PostureWaypoint w;
    w.time = R.number(t, "time_s", where + ".");
    const double pitch = R.number(t, "pitch_deg", where + ".", 0.0), roll = R.number(t, "roll_deg", where + ".", 0.0);
    if (std::abs(pitch) > 90 || std::abs(roll) > 90) R.fail(&t, where, "pitch_deg and roll_deg must lie within +-90");
    if (w.time < 0) R.fail(t.get("time_s"), where + ".time_s", "must be >= 0");
    if (!s.desired.empty() && !(w.time > s.desired.back().time))
      R.fail(t.get("time_s"), where + ".time_s", "the waypoints' times must increase");
    // A waypoint the simulation never reaches would be ignored without a word.
    if (w.time > s.duration) R.fail(t.get("time_s"), where + ".time_s", "after duration_s: the simulation never reaches it");
    w.pitch = pitch * kDeg;
    w.roll = roll * kDeg;
    s.desired.push_back(w);
  }
  s.seat_acceleration = read_pulses(R, doc, "seat_acceleration", "m_s2", s.duration);
  s.shoulder_push = read_pulses(R, doc, "shoulder_push", "n", s.duration);
  return s;
}

}  // namespace trunkfes
