#include <exception>
#include <iostream>
#include <string>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"trunkfes: design a seated-posture neuroprosthesis (FES of trunk and hip muscles)"};
  app.set_version_flag("--version", std::string("trunkfes ") + TRUNKFES_VERSION);
  app.require_subcommand(1);
  trunkfes::cli::add_inspect(app);
  trunkfes::cli::add_muscle_analysis(app);
  trunkfes::cli::add_bench(app);
  trunkfes::cli::add_verify(app);
  trunkfes::cli::add_posture(app);
  trunkfes::cli::add_study(app);
  trunkfes::cli::add_track(app);
  trunkfes::cli::add_export_model(app);
  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known |= sub->get_name() == cmd;
    if (!known) {
      std::cerr << "trunkfes: error: unknown command '" << cmd << "' (commands: inspect, muscle-analysis, verify, study, posture, track, export-model, bench; see --help)\n";
      return 1;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "trunkfes: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
