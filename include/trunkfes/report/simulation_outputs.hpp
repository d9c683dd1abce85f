// The folder of `trunkfes simulate`: the seated user's motion under the
// posture controller, for OpenSim and for the engineer.
//   motion.mot          every model coordinate per controller period (OpenSim motion, degrees
//                       for rotational coordinates): opens and plays on the model in OpenSim
//   excitations.sto     per channel, the commanded excitation and the activation
//   forces.sto          per case muscle, its force (N)
//   posture.sto         trunk pitch and roll, measured and desired, the disturbances
//   simulation.json     the verdict (held or fell, when), the tracking errors, the settings, the
//                       study, model and scenario files with the FNV-1a 64 of their bytes
//   and, with figures, tracking_error (pitch and roll error against time) and posture (measured
//   against desired).
#pragma once
#include <filesystem>
#include <string>

#include <trunkfes/dynamics/closed_loop.hpp>

namespace trunkfes {

struct SimulationProvenance {
  std::string study_file, study_text, model_file, model_text, scenario_file, scenario_text;
  bool figures = true;
};

struct SimulationRun {
  const Model& model;
  const ControllerTable& table;
  const Scenario& scenario;
  const SimulationSettings& settings;
  const SimulationResult& result;
};

void write_simulation_outputs(const SimulationRun& run, const SimulationProvenance& p, const std::filesystem::path& dir);

}  // namespace trunkfes
