#include "posture/posture.hpp"

#include <stdexcept>

namespace trunkfes {
namespace {

int required(const Model& m, const std::string& name) {
  const int c = m.find_coordinate(name);
  if (c < 0) throw std::invalid_argument(m.source_file + ": posture coordinate '" + name + "' is not in the model");
  if (!m.coordinates[c].is_free())
    throw std::invalid_argument(m.source_file + ": posture coordinate '" + name + "' is not free (locked or coupled)");
  return c;
}

// Sum of d q_k / d q_independent over the coordinates whose name ends like the independent one's
// suffix (e.g. every "*_flexion" driven by "L5_S1_flexion").
double total_gain(const Model& m, int independent, const std::string& suffix) {
  const Eigen::MatrixXd C = coupler_jacobian(m, m.default_coordinates());
  double g = 0.0;
  for (std::size_t k = 0; k < m.coordinates.size(); ++k) {
    const std::string& n = m.coordinates[k].name;
    if (n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      g += C(static_cast<Eigen::Index>(k), independent);
  }
  return g;
}

std::string suffix_of(const std::string& name) {
  const auto pos = name.find('_', name.find('_') + 1);  // "L5_S1_flexion" -> "_flexion"
  return pos == std::string::npos ? name : name.substr(pos);
}

}  // namespace

SeatedPostureMap make_seated_posture_map(const Model& model, const SeatedPostureSettings& s) {
  if (!(s.lumbar_to_pelvic_ratio >= 0.0)) throw std::invalid_argument("lumbar-to-pelvic ratio must be >= 0");
  SeatedPostureMap map;
  map.pelvic_pitch = required(model, s.pelvic_pitch);
  map.lumbar_flexion = required(model, s.lumbar_flexion);
  map.lumbar_lateral_bending = required(model, s.lumbar_lateral_bending);
  map.lumbar_axial_rotation = required(model, s.lumbar_axial_rotation);
  map.lumbar_to_pelvic_ratio = s.lumbar_to_pelvic_ratio;
  map.flexion_gain = total_gain(model, map.lumbar_flexion, suffix_of(s.lumbar_flexion));
  map.lateral_gain = total_gain(model, map.lumbar_lateral_bending, suffix_of(s.lumbar_lateral_bending));
  return map;
}

double pelvic_pitch_of(const SeatedPostureMap& map, double pitch) { return pitch / (1.0 + map.lumbar_to_pelvic_ratio); }

void apply_posture(const Model& model, const SeatedPostureMap& map, double pitch, double roll, std::vector<double>& q) {
  const double pelvic = pelvic_pitch_of(map, pitch);
  q[map.pelvic_pitch] = pelvic;
  q[map.lumbar_flexion] = (pitch - pelvic) / map.flexion_gain;
  q[map.lumbar_lateral_bending] = roll / map.lateral_gain;
  q[map.lumbar_axial_rotation] = 0.0;
  apply_couplers(model, q);
}

}  // namespace trunkfes
