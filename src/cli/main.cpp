#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/setup/builtin.hpp>
#include <trunkfes/statics/statics.hpp>
#include <trunkfes/study/study_settings.hpp>
#include "cli/commands.hpp"
#include "cli/processes.hpp"
#include "cli/run_size.hpp"

namespace trunkfes::cli {
Model load_model(const std::string& path) {
  Model model = read_osim_file(path);
  for (std::string& w : default_pose_muscle_warnings(model)) model.warnings.push_back(std::move(w));
  return model;
}

Model load_study_model(const StudyDefinition& study) {
  Model model = load_model(study.model_path);
  apply_strength_profile(model, study);
  return model;
}

Model load_model_or_builtin(const std::string& path) {
  if (!path.empty()) return load_model(path);
  Model model = read_osim_string(std::string(builtin_seated_model_osim()), kBuiltinModelLabel);
  for (std::string& w : default_pose_muscle_warnings(model)) model.warnings.push_back(std::move(w));
  return model;
}

StudyDefinition read_study_or_builtin(const std::string& path) {
  if (!path.empty()) return read_study_file(path);
  return read_study_string(std::string(builtin_reference_study_toml()), "studies/reference.toml (built-in)");
}

namespace {
// The folders the reference study may be in, in the order they are tried.
std::vector<std::filesystem::path> reference_study_candidates() {
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return found;
  const std::filesystem::path bin = exe.parent_path();
  found.push_back(bin.parent_path() / TRUNKFES_DATA_SUBDIR / "studies" / "reference.toml");
  // A binary that has not been installed runs from its build tree: the checkout it was built from.
  if (std::filesystem::equivalent(bin, TRUNKFES_BUILD_TREE, ec))
    found.push_back(std::filesystem::path(TRUNKFES_SOURCE_TREE) / "studies" / "reference.toml");
  return found;
}
}  // namespace

CLI::Option* add_study_argument(CLI::App* cmd, std::string& file, const std::string& description) {
  return cmd->add_option("STUDY", file, description + "; left out: the reference study installed with trunkfes");
}

void resolve_study_argument(std::string& file) {
  if (!file.empty()) return;
  std::string tried;
  for (const auto& path : reference_study_candidates()) {
    if (std::filesystem::is_regular_file(path)) {
      file = path.string();
      std::cerr << "trunkfes: no study file given: the reference study, " << file << "\n";
      return;
    }
    tried += (tried.empty() ? "" : ", ") + path.string();
  }
  throw InputError("no study file given, and the reference study is not installed (looked for " +
                   (tried.empty() ? std::string("the binary's folder, which cannot be read") : tried) + "): give STUDY.toml");
}

void print_model_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::cerr << "trunkfes: warning: " << w << "\n";
}
}  // namespace trunkfes::cli

namespace {
// The commands as registered, for the errors that list them.
std::string command_list(CLI::App& app) {
  std::string list;
  for (const auto* sub : app.get_subcommands({})) list += (list.empty() ? "" : ", ") + sub->get_name();
  return list;
}
}  // namespace

// The command line, parsed and run: the exit status (see the footer).
static int run(int argc, char** argv) {
  CLI::App app{"trunkfes: design a seated-posture neuroprosthesis (FES of trunk and hip muscles)"};
  app.footer(
      "Exit status: 0 done (an infeasible posture or frame is an answer, not an error); 1 the run failed (a file,\n"
      "model, study or output folder that cannot be used: the message names it); 2 the command line is wrong;\n"
      "3 verify wrote everything but an asserted check missed.");
  app.set_version_flag("--version", std::string("trunkfes ") + TRUNKFES_VERSION);
  app.require_subcommand(1);
  trunkfes::cli::add_inspect(app);
  trunkfes::cli::add_muscle_analysis(app);
  trunkfes::cli::add_bench(app);
  trunkfes::cli::add_verify(app);
  trunkfes::cli::add_posture(app);
  trunkfes::cli::add_study(app);
  trunkfes::cli::add_select(app);
  trunkfes::cli::add_robustness(app);
  trunkfes::cli::add_calibrate(app);
  trunkfes::cli::add_track(app);
  trunkfes::cli::add_export_model(app);
  trunkfes::cli::add_export_controller(app);
  trunkfes::cli::add_simulate(app);
  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known |= sub->get_name() == cmd;
    if (!known) {
      std::cerr << "trunkfes: error: unknown command '" << cmd << "' (commands: " << command_list(app) << "; see --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status (verify: 3), its message already printed
  } catch (const CLI::ParseError& e) {
    std::cerr << "trunkfes: error: " << e.what() << " (commands: " << command_list(app)
              << "; see trunkfes --help or trunkfes COMMAND --help)\n";
    return 2;
  } catch (const trunkfes::cli::UsageError& e) {
    if (trunkfes::cli::processes().rank == 0) std::cerr << "trunkfes: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // Everything was unwound (no results folder is left half written); the estimate says how much
    // the run was expected to take.
    std::cerr << "trunkfes: error: " << trunkfes::cli::out_of_memory_message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    // Under mpirun every process meets the same input errors: rank 0 tells them.
    if (trunkfes::cli::processes().rank == 0) std::cerr << "trunkfes: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  int status = 1;
  try {
    trunkfes::cli::start_processes(argc, argv);
    status = run(argc, argv);
  } catch (const std::exception& e) {  // building the command line itself failed (out of memory), or mpirun without MPI
    std::cerr << "trunkfes: error: " << e.what() << "\n";
  }
  trunkfes::cli::finish_processes();
  return status;
}
