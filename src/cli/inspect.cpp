#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/model/units.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {
namespace {
// The bodies of a muscle's first and last path points: where it runs from and to.
std::pair<std::string, std::string> muscle_ends(const Model& m, const Muscle& mu) {
  if (mu.points.empty()) return {"", ""};
  return {m.bodies[mu.points.front().body].name, m.bodies[mu.points.back().body].name};
}

const char* motion_name(MotionType t) {
  switch (t) {
    case MotionType::Rotational:
      return "rotational";
    case MotionType::Translational:
      return "translational";
    case MotionType::Coupled:
      return "coupled";
  }
  return "?";
}
const char* shape_name(WrapShape s) {
  switch (s) {
    case WrapShape::Cylinder:
      return "cylinder";
    case WrapShape::Sphere:
      return "sphere";
    case WrapShape::Ellipsoid:
      return "ellipsoid";
  }
  return "?";
}
std::string status_of(const Model& m, const Coordinate& c) {
  if (c.coupler >= 0) return "coupled to " + m.coordinates[m.couplers[c.coupler].independent].name;
  if (c.locked) return "locked";
  if (c.prescribed) return "prescribed (held at default)";
  return "free";
}
struct CoordinateCounts {
  int free = 0, coupled = 0, locked = 0;
};
CoordinateCounts count_coordinates(const Model& m) {
  CoordinateCounts n;
  for (const Coordinate& c : m.coordinates) {
    n.free += c.is_free();
    n.coupled += c.coupler >= 0;
    n.locked += (c.locked || c.prescribed) && c.coupler < 0;
  }
  return n;
}
double shown(const Coordinate& c, double v) { return c.motion_type == MotionType::Translational ? v : v * kDegPerRad; }
const char* unit(const Coordinate& c) { return c.motion_type == MotionType::Translational ? "m" : "deg"; }

nlohmann::json to_json(const Model& m) {
  using nlohmann::json;
  json j;
  j["name"] = m.name;
  j["file"] = m.source_file;
  j["total_mass_kg"] = m.total_mass();
  j["gravity"] = {m.gravity.x(), m.gravity.y(), m.gravity.z()};
  for (const Body& b : m.bodies)
    j["bodies"].push_back(
        {{"name", b.name}, {"mass_kg", b.mass}, {"parent_joint", b.parent_joint >= 0 ? m.joints[b.parent_joint].name : ""}});
  for (const Joint& jt : m.joints) {
    json c = json::array();
    for (int k : jt.coordinates) c.push_back(m.coordinates[k].name);
    j["joints"].push_back({{"name", jt.name},
                           {"type", jt.type},
                           {"parent", m.bodies[jt.parent_body].name},
                           {"child", m.bodies[jt.child_body].name},
                           {"coordinates", c}});
  }
  for (const Coordinate& c : m.coordinates) {
    j["coordinates"].push_back({{"name", c.name},
                                {"motion_type", motion_name(c.motion_type)},
                                {"default", c.default_value},
                                {"range", {c.range_min, c.range_max}},
                                {"status", status_of(m, c)},
                                {"clamped", c.clamped}});
  }
  const CoordinateCounts n = count_coordinates(m);
  j["coordinate_counts"] = {{"total", m.coordinates.size()}, {"free", n.free}, {"coupled", n.coupled}, {"locked", n.locked}};
  std::map<std::string, int> by_class;
  for (const Muscle& mu : m.muscles) ++by_class[mu.type];
  j["muscles_by_class"] = by_class;
  j["muscle_count"] = m.muscles.size();
  j["muscles"] = json::array();
  for (const Muscle& mu : m.muscles) {
    const auto [from, to] = muscle_ends(m, mu);
    j["muscles"].push_back({{"name", mu.name},
                            {"class", mu.type},
                            {"applies_force", mu.applies_force},
                            {"origin_body", from},
                            {"insertion_body", to},
                            {"max_isometric_force_N", mu.max_isometric_force},
                            {"optimal_fiber_length_m", mu.optimal_fiber_length},
                            {"tendon_slack_length_m", mu.tendon_slack_length},
                            {"pennation_angle_at_optimal_deg", degrees_of(mu.pennation_angle_at_optimal)},
                            {"path_points", mu.points.size()},
                            {"wraps", mu.wraps.size()}});
  }
  for (const WrapObject& w : m.wrap_objects)
    j["wrap_objects"].push_back(
        {{"name", w.name}, {"shape", shape_name(w.shape)}, {"body", m.bodies[w.body].name}, {"active", w.active}});
  if (m.wrap_objects.empty()) j["wrap_objects"] = json::array();
  j["warnings"] = m.warnings;
  return j;
}

// Every muscle by name, the names a study's [segments] list.
void print_muscles(const Model& m) {
  if (m.muscles.empty()) return;
  std::cout << "  " << std::left << std::setw(22) << "name" << std::setw(28) << "path (first -> last body)" << std::right
            << std::setw(10) << "Fmax N" << std::setw(10) << "lopt m" << std::setw(10) << "lts m" << std::setw(9) << "penn deg"
            << std::setw(8) << "points" << std::setw(7) << "wraps"
            << "\n";
  for (const Muscle& mu : m.muscles) {
    const auto [from, to] = muscle_ends(m, mu);
    std::cout << "  " << std::left << std::setw(22) << mu.name << std::setw(28) << (from + " -> " + to) << std::right
              << std::fixed << std::setprecision(1) << std::setw(10) << mu.max_isometric_force << std::setprecision(4)
              << std::setw(10) << mu.optimal_fiber_length << std::setw(10) << mu.tendon_slack_length << std::setprecision(1)
              << std::setw(9) << degrees_of(mu.pennation_angle_at_optimal) << std::setw(8) << mu.points.size() << std::setw(7)
              << mu.wraps.size() << (mu.applies_force ? "" : "  (applies no force)") << "\n";
  }
}

void print_text(const Model& m) {
  std::cout << "Model " << m.name << " (" << m.source_file << ")\n";
  std::cout << "Bodies: " << m.bodies.size() << ", total mass " << std::fixed << std::setprecision(3) << m.total_mass()
            << " kg\n";
  for (const Body& b : m.bodies)
    std::cout << "  " << std::left << std::setw(22) << b.name << std::right << std::setw(9) << b.mass << " kg"
              << (b.parent_joint >= 0 ? "  joint " + m.joints[b.parent_joint].name : std::string("  (ground)")) << "\n";
  std::cout << "Joints: " << m.joints.size() << "\n";
  for (const Joint& j : m.joints) {
    std::cout << "  " << std::left << std::setw(22) << j.name << std::setw(15) << j.type << m.bodies[j.parent_body].name << " -> "
              << m.bodies[j.child_body].name;
    for (int k : j.coordinates) std::cout << (k == j.coordinates.front() ? "  [" : ", ") << m.coordinates[k].name;
    std::cout << (j.coordinates.empty() ? "" : "]") << "\n";
  }
  const CoordinateCounts n = count_coordinates(m);
  std::cout << "Coordinates: " << m.coordinates.size() << " (free " << n.free << ", coupled " << n.coupled << ", locked "
            << n.locked << ")\n";
  std::cout << std::setprecision(2);
  for (const Coordinate& c : m.coordinates)
    std::cout << "  " << std::left << std::setw(26) << c.name << std::setw(14) << motion_name(c.motion_type) << std::right
              << "default " << std::setw(8) << shown(c, c.default_value) << " " << unit(c) << "  range [" << shown(c, c.range_min)
              << ", " << shown(c, c.range_max) << "]  " << status_of(m, c) << "\n";
  std::map<std::string, int> by_class;
  for (const Muscle& mu : m.muscles) ++by_class[mu.type];
  std::cout << "Muscles: " << m.muscles.size() << "\n";
  for (const auto& [cls, n] : by_class) std::cout << "  " << std::left << std::setw(32) << cls << std::right << n << "\n";
  print_muscles(m);
  std::map<std::string, int> by_shape;
  for (const WrapObject& w : m.wrap_objects) ++by_shape[shape_name(w.shape)];
  std::cout << "Wrap objects: " << m.wrap_objects.size();
  for (const auto& [s, n] : by_shape) std::cout << (s == by_shape.begin()->first ? " (" : ", ") << n << " " << s;
  std::cout << (by_shape.empty() ? "" : ")") << "\n";
  for (const WrapObject& w : m.wrap_objects)
    std::cout << "  " << std::left << std::setw(26) << w.name << std::setw(10) << shape_name(w.shape) << "on "
              << m.bodies[w.body].name << (w.active ? "" : " (inactive)") << "\n";
  std::cout << "Warnings: " << m.warnings.size() << "\n";
  for (const auto& w : m.warnings) std::cout << "  " << w << "\n";
}

}  // namespace

void add_inspect(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Print what was read from an OpenSim model file");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "OpenSim 4 model (.osim)")->required();
  cmd->add_flag("--json", *json, "Machine-readable output");
  cmd->callback([file, json] {
    const Model m = load_model(*file);
    if (*json)
      std::cout << to_json(m).dump(2) << "\n";
    else
      print_text(m);
  });
}

}  // namespace trunkfes::cli
