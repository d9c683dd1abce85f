#include <trunkfes/statics/muscle_analysis.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

int settable_coordinate(const Model& model, const std::string& name) {
  const int c = model.find_coordinate(name);
  if (c < 0) throw InputError("the model has no coordinate '" + name + "'");
  if (model.coordinates[c].coupler >= 0)
    throw InputError("coordinate '" + name + "' is driven by a coupler; set " +
                     model.coordinates[model.couplers[model.coordinates[c].coupler].independent].name + " instead");
  return c;
}

bool is_angle(const Coordinate& c) { return c.motion_type != MotionType::Translational; }

double coordinate_value(const Coordinate& c, double given, AngleUnit unit) {
  return is_angle(c) && unit == AngleUnit::Degrees ? given * kDeg : given;
}

std::vector<double> sweep_values(double from, double to, double step) {
  if (!(step > 0)) throw InputError("the step must be positive");
  if (to < from) throw InputError("TO is smaller than FROM (empty sweep)");
  // Counted in floating point first: a huge count must be refused, not overflow a long.
  const double count = std::floor((to - from) / step + 1e-9) + 1;
  if (!(count <= 1e6)) throw InputError("more than 10^6 poses");
  std::vector<double> values;
  for (long i = 0; i < static_cast<long>(count); ++i) values.push_back(from + step * static_cast<double>(i));
  return values;
}

std::vector<int> coupled_coordinates(const Model& model) {
  std::vector<int> out;
  for (std::size_t c = 0; c < model.coordinates.size(); ++c) {
    const int cp = model.coordinates[c].coupler;
    if (cp >= 0 &&
        model.coordinates[static_cast<std::size_t>(model.couplers[static_cast<std::size_t>(cp)].independent)].is_free())
      out.push_back(static_cast<int>(c));
  }
  return out;
}

double opensim_coupled_moment_arm(const Model& model, const PoseWorkspace& ws, int muscle, int coordinate) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (coordinate < 0 || static_cast<std::size_t>(coordinate) >= model.coordinates.size()) return nan;
  const int cp = model.coordinates[static_cast<std::size_t>(coordinate)].coupler;
  if (cp < 0) return nan;
  const int independent = model.couplers[static_cast<std::size_t>(cp)].independent;
  const auto j = std::find(ws.free.begin(), ws.free.end(), independent);
  if (j == ws.free.end()) return nan;
  const double slope = ws.coupler(coordinate, independent);
  if (slope == 0.0) return nan;
  return ws.moment_arm_generalized(muscle, static_cast<Eigen::Index>(j - ws.free.begin())) / slope;
}

std::vector<WrapEvent> run_muscle_analysis(const Model& model, const std::vector<std::pair<int, double>>& held, int swept,
                                           const std::vector<double>& swept_values, PoseWorkspace& ws,
                                           const std::function<void(std::size_t, const PoseWorkspace&)>& visit) {
  const std::size_t poses = swept_values.empty() ? 1 : swept_values.size();
  std::vector<WrapEvent> events;
  std::vector<std::vector<unsigned char>> last_wraps(model.muscles.size());
  std::vector<std::pair<int, double>> values;
  for (std::size_t p = 0; p < poses; ++p) {
    values = held;
    if (!swept_values.empty()) values.emplace_back(swept, swept_values[p]);
    set_coordinates(model, ws.kin, values);
    evaluate_pose(model, ws);
    visit(p, ws);
    for (std::size_t m = 0; m < model.muscles.size(); ++m) {
      const auto& active = ws.geometry.paths[m].wrap_active;
      if (p > 0)
        for (std::size_t w = 0; w < active.size(); ++w)
          if (active[w] != last_wraps[m][w])
            events.push_back({static_cast<int>(m), static_cast<int>(w), active[w] != 0, p - 1, p});
      last_wraps[m] = active;
    }
  }
  return events;
}

}  // namespace trunkfes
