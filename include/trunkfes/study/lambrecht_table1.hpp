// Lambrecht et al. 2009's Table 1: the muscle parameters of the seated model's 18 segments (one side; the model has
// each as SEGMENT_r and SEGMENT_l), as published, before the reference study's strength tuning
// (the tuned values are in models/seated_trunk_hip.osim; what changed is in
// models/seated_trunk_hip.md). The one copy of the table: the model generator builds from it,
// verification checks specific tension against its PCSA.
#pragma once
#include <array>
#include <string_view>

namespace trunkfes {

struct SegmentParameters {
  std::string_view name;              // segment abbreviation (ES, LD1, ..., PM)
  double optimal_fiber_length;        // m
  double tendon_slack_length;         // m
  double pennation_angle_deg;         // at optimal fibre length
  double pcsa_cm2;                    // physiological cross-sectional area
  double specific_tension_n_per_cm2;  // Fmax / PCSA
  double max_isometric_force;         // N (PCSA x specific tension, as tabulated)
};

inline constexpr std::array<SegmentParameters, 18> kLambrechtTable1 = {{
    {"ES", 0.127, 0.325, 13.0, 26.00, 57.6, 1497.0},
    {"LD1", 0.328, 0.111, 0.0, 2.00, 57.6, 115.2},
    {"LD2", 0.321, 0.142, 0.0, 2.10, 57.6, 121.0},
    {"RA", 0.280, 0.076, 0.0, 6.80, 22.0, 149.6},
    {"EO", 0.129, 0.029, 0.0, 6.85, 22.0, 150.7},
    {"IO", 0.091, 0.031, 0.0, 5.68, 22.0, 125.0},
    {"QL", 0.073, 0.045, 7.4, 6.40, 57.6, 368.6},
    {"G1", 0.156, 0.144, 5.0, 15.01, 32.0, 480.4},
    {"G2", 0.162, 0.146, 0.0, 21.51, 32.0, 688.2},
    {"G3", 0.158, 0.167, 5.0, 14.43, 32.0, 461.8},
    {"AM", 0.131, 0.260, 5.0, 17.41, 32.0, 557.1},
    {"SM", 0.080, 0.359, 15.0, 16.86, 32.0, 539.5},
    {"ST", 0.201, 0.262, 5.0, 5.37, 32.0, 171.8},
    {"BF", 0.109, 0.341, 0.0, 11.74, 32.0, 375.7},
    {"RF", 0.084, 0.346, 5.0, 12.73, 32.0, 778.0},
    {"SA", 0.579, 0.040, 0.0, 1.70, 32.0, 103.9},
    {"IL", 0.100, 0.090, 7.0, 8.50, 50.0, 425.0},
    {"PM", 0.137, 0.183, 8.0, 14.70, 50.0, 735.0},
}};

}  // namespace trunkfes
