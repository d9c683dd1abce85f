// `trunkfes export-model`: a model as an OpenSim 4 .osim file, optionally with a
// study's seated posture as the coordinates' default values (what OpenSim shows
// when it opens the file).
#include <cmath>
#include <iostream>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/osim_writer.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"

namespace trunkfes::cli {

void add_export_model(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-model",
                                 "Write a model as an OpenSim 4 .osim file (the built-in one, or a study's model "
                                 "with the study's seated posture as the coordinates' defaults)");
  struct Options {
    std::string model, study, out;
    double pitch = 0, roll = 0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("MODEL", o->model, "Model file (default: the study's model, else the built-in seated trunk-hip model)");
  cmd->add_option("--study", o->study, "Study file: its [seated] posture becomes the coordinates' default values");
  cmd->add_option("--pitch", o->pitch, "Trunk pitch of that posture (deg, with --study)");
  cmd->add_option("--roll", o->roll, "Trunk roll of that posture (deg, with --study)");
  cmd->add_option("-o,--output", o->out, "Output .osim file")->required();
  cmd->callback([o] {
    if (!std::isfinite(o->pitch) || !std::isfinite(o->roll)) throw UsageError("--pitch and --roll must be finite numbers");
    if (o->study.empty() && (o->pitch != 0 || o->roll != 0)) throw UsageError("--pitch and --roll need --study");
    check_output_file(o->out);  // before the work
    std::string path = o->model, credits;
    Model model;
    if (!o->study.empty()) {
      const StudyDefinition study = read_study_file(o->study);
      if (path.empty()) path = study.model_path;
      model = read_osim_file(path);
      apply_strength_profile(model, study);
      const SeatedSetup setup = make_study_setup(model, study);
      std::vector<double> q;
      apply_posture(model, setup.configuration, o->pitch * kDeg, o->roll * kDeg, q);
      for (std::size_t k = 0; k < q.size(); ++k) model.coordinates[k].default_value = q[k];
      // Gravity as the seat sees it (turned by the study's seated pelvic tilt), so that OpenSim shows
      // the seated user as the study has them; a study run on this file would turn it again.
      model.gravity = nominal_seat_gravity(model, setup);
      credits = "Written by trunkfes export-model from " + path + ", default pose: study " + o->study + " at trunk pitch " +
                std::to_string(o->pitch) + " deg, roll " + std::to_string(o->roll) +
                " deg; gravity turned by the study's seated pelvic tilt (" +
                std::to_string(setup.configuration.pelvic_tilt * kDegPerRad) + " deg).";
    } else {
      model = path.empty() ? load_model_or_builtin("") : read_osim_file(path);
      credits = "Written by trunkfes export-model from " + (path.empty() ? std::string(kBuiltinModelLabel) : path) + ".";
    }
    write_osim_file(model, o->out, credits);
    std::cout << "wrote " << o->out << " (" << model.bodies.size() - 1 << " bodies, " << model.joints.size() << " joints, "
              << model.coordinates.size() << " coordinates, " << model.couplers.size() << " couplers, " << model.muscles.size()
              << " muscles)\n";
  });
}

}  // namespace trunkfes::cli
