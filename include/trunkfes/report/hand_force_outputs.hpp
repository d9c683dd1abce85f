// hand_force/ of a results folder ([outputs] hand_force):
//   hand_force.csv               per case and grid posture: held unloaded, the largest lift, push,
//                                pull and side pushes (N), the sagittal polygon's size
//   case_NN_sagittal.csv         per grid posture the sagittal polygon's vertices (forward, up; N)
//   case_NN_polytopes.json       the 3D polytope at each of [outputs] hand_force_postures
//   and, with figures, per case: case_NN_directions (maps of lift, push, pull, side pushes),
//   case_NN_sagittal (polygons at roll 0 over pitch), case_NN_polytope_N (the 3D polytope's three
//   projections with the sagittal slice).
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/analysis/hand_force.hpp>

namespace trunkfes {

// Writes dir/hand_force/ (OutputError naming the file on failure).
void write_hand_force_outputs(const HandForceStudy& hf, bool figures, const std::filesystem::path& dir);

// The report's section on them (links and images relative to the results folder).
std::string hand_force_section_html(const HandForceStudy& hf, bool figures);

}  // namespace trunkfes
