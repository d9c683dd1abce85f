// Seated posture -> model coordinates (Lambrecht et al. 2009's seated posture), for any
// model: a posture is (trunk pitch, trunk roll); trunk pitch = pelvic pitch +
// lumbar pitch split by the lumbar-to-pelvic ratio; trunk roll is the total
// lumbar lateral bend; axial twist is zero. The study file says which model
// coordinates measure each of these angles (a weighted sum of coordinates)
// and which free coordinates move to set it (the model's own couplers then
// drive the others); every other coordinate is held at a fixed value.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <trunkfes/model/model.hpp>

namespace trunkfes {

// A weighted sum of coordinates, by name (as a study file gives it) ...
using CoordinateWeights = std::vector<std::pair<std::string, double>>;
// ... and resolved to coordinate indices.
struct CoordinateCombination {
  std::vector<std::pair<int, double>> terms;
  // sum_k w_k v_k over any per-coordinate values (coordinates, generalized forces)
  template <class Values>
  double of(const Values& v) const {
    double s = 0.0;
    for (const auto& [k, w] : terms) s += w * v[k];
    return s;
  }
};

// Resolves names to coordinate indices; throws InputError naming the
// model file, `role` and the coordinate the model lacks.
CoordinateCombination resolve_coordinates(const Model& model, const CoordinateWeights& weights, const std::string& role);

struct SeatedConfigurationSettings {
  // Coordinates not named below: the model's default values, or zero.
  bool others_at_default = true;
  // Coordinates set to weight x the subject's femur angle / knee flexion.
  CoordinateWeights femur_angle, knee_flexion;
  CoordinateWeights fixed_deg, fixed_m;  // rotational coordinate -> degrees, translational -> metres
  // One posture angle: `sum` measures it (coupled coordinates included);
  // `move` is the direction in free coordinates that sets it (empty: the one
  // free coordinate the sum's terms depend on, with weight 1).
  struct Angle {
    CoordinateWeights sum, move;
  };
  Angle pelvic_pitch, lumbar_pitch, trunk_roll, axial_twist;  // axial twist may be left empty (not set)
  double lumbar_to_pelvic_ratio = 2.22;                       // The reference study: pelvic pitch = trunk pitch / (1 + ratio)
  // Posterior tilt of the pelvis (and of the seat and femurs with it) relative to gravity at the
  // nominal posture, compared with the model's own orientation; the lumbar spine takes the same
  // flexion at nominal so that the thorax is upright. rad.
  double pelvic_tilt = 0.0;
};

struct SeatedConfiguration {
  std::vector<double> base;  // every coordinate at the nominal posture (lumbar pitch at nominal_lumbar_pitch)
  struct Angle {
    CoordinateCombination sum;
    std::vector<std::pair<int, double>> move;  // free coordinates
    double gain = 1.0;                         // d sum / d (unit move), through the couplers
    bool set = false;                          // false: not part of this configuration
  };
  Angle pelvic_pitch, lumbar_pitch, trunk_roll, axial_twist;
  double lumbar_to_pelvic_ratio = 2.22;
  // Lumbar pitch at the nominal posture (rad): the seated pelvic tilt, so the thorax is upright.
  // Posture angles are measured from nominal: lumbar pitch = its sum - this.
  double nominal_lumbar_pitch = 0.0;
  double pelvic_tilt = 0.0;  // rad, the setting (see SeatedConfigurationSettings)
};

// Resolves the names; throws InputError naming the coordinate or
// angle that is unknown, not free where it must be, or cannot set its angle
// (zero gain), or when moving one angle changes another.
SeatedConfiguration make_seated_configuration(const Model& model, const SeatedConfigurationSettings& settings,
                                              double femur_angle_rad, double knee_flexion_rad);

// q = the configuration's coordinates at this posture, couplers applied.
void apply_posture(const Model& model, const SeatedConfiguration& config, double trunk_pitch_rad, double trunk_roll_rad,
                   std::vector<double>& q);

// Sets one angle's sum alone (the others as in q), couplers applied: for sweeps of a
// single angle (verification). `value_rad` is the sum itself, not relative to nominal.
void set_posture_angle(const Model& model, const SeatedConfiguration::Angle& angle, double value_rad, std::vector<double>& q);

double pelvic_pitch_of(const SeatedConfiguration& config, double trunk_pitch_rad);

// The first coordinate of q (couplers applied) that is not finite or lies
// outside the model's range for it (1e-9 slack), or -1.
int coordinate_out_of_range(const Model& model, const std::vector<double>& q);
// Why q (couplers applied) cannot be evaluated, or "" when it can: "coordinate 'pelvic_pitch' at
// 1e+302 deg, outside its range -90 to 90 deg" (degrees for rotational coordinates, metres
// otherwise; NaN lies outside every range).
std::string coordinate_range_error(const Model& model, const std::vector<double>& q);

// Why this posture cannot be evaluated, or "" when it can: the angles must be
// finite and, after the posture mapping, every coordinate inside the model's
// range for it (Coordinate::range_min..range_max, 1e-9 slack). The message
// names the posture, the coordinate, its value and its range (degrees for
// rotational coordinates, metres otherwise).
std::string posture_range_error(const Model& model, const SeatedConfiguration& config, double trunk_pitch_rad,
                                double trunk_roll_rad);

// The posture a coordinate vector (couplers applied) is in: trunk pitch =
// pelvic + lumbar pitch, trunk roll. For recorded motions.
struct TrunkPosture {
  double pitch = 0, roll = 0, pelvic_pitch = 0, lumbar_pitch = 0, axial_twist = 0;  // rad
};
TrunkPosture posture_of(const SeatedConfiguration& config, const std::vector<double>& q);

// The posture of a recorded frame of coordinate values (model units: rad, m): the coordinates not
// recorded at the configuration's base, coupled ones from their couplers unless recorded themselves.
TrunkPosture posture_of_recorded(const Model& model, const SeatedConfiguration& config,
                                 const std::vector<std::pair<int, double>>& recorded);

// Whether a record of this coordinate tells a posture angle: it is in one of the angle sums, or it
// drives (through a coupler) a coordinate that is.
bool measures_posture(const Model& model, const SeatedConfiguration& config, int coordinate);

}  // namespace trunkfes
