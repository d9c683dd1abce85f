// Seated posture -> model coordinates (SPEC section 1, "Posture"): a posture
// is (trunk pitch, trunk roll); trunk pitch = pelvic pitch + lumbar pitch with
// a fixed lumbar-to-pelvic ratio; trunk roll is total lumbar lateral bend;
// axial twist is zero. Lumbar totals follow the model's own couplers.
#pragma once
#include <string>

#include "model/model.hpp"

namespace trunkfes {

struct SeatedPostureSettings {
  double lumbar_to_pelvic_ratio = 2.22;  // SPEC: pelvic pitch = pitch / (1 + ratio)
  std::string pelvic_pitch = "pelvic_pitch";
  std::string lumbar_flexion = "L5_S1_flexion";
  std::string lumbar_lateral_bending = "L5_S1_lateral_bending";
  std::string lumbar_axial_rotation = "L5_S1_axial_rotation";
};

struct SeatedPostureMap {
  int pelvic_pitch = -1, lumbar_flexion = -1, lumbar_lateral_bending = -1, lumbar_axial_rotation = -1;
  double lumbar_to_pelvic_ratio = 2.22;
  // Total lumbar flexion (lateral bend) per unit of the independent coordinate:
  // the sum over every coordinate it drives about the same kind of axis.
  double flexion_gain = 1.0, lateral_gain = 1.0;
};

// Throws std::invalid_argument naming a coordinate the model lacks.
SeatedPostureMap make_seated_posture_map(const Model& model, const SeatedPostureSettings& settings = {});

// Writes the posture into q (other coordinates untouched) and applies the couplers.
void apply_posture(const Model& model, const SeatedPostureMap& map, double trunk_pitch_rad, double trunk_roll_rad,
                   std::vector<double>& q);

double pelvic_pitch_of(const SeatedPostureMap& map, double trunk_pitch_rad);

}  // namespace trunkfes
