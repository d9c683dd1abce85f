// The command line is thin: each command parses its options and calls the engine.
#pragma once
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <trunkfes/model/error.hpp>
#include <trunkfes/model/model.hpp>
#include <trunkfes/setup/study_file.hpp>

namespace trunkfes::cli {

// A command line that names something it cannot mean (a duplicate case id, a
// flag contradicting the file): exit status 2, like CLI11's own parse errors.
struct UsageError : InputError {
  using InputError::InputError;
};

// Reads a model file and adds to its warnings the muscles that do nothing at its default pose
// (default_pose_muscle_warnings): what every command that uses a model's muscles loads.
Model load_model(const std::string& path);
// The study's model as load_model reads it, with the study's strength profile applied.
Model load_study_model(const StudyDefinition& study);

// The model's load warnings (skipped elements, degenerate muscles) on stderr,
// each as "trunkfes: warning: ...".
void print_model_warnings(const std::vector<std::string>& warnings);

// "1 case", "29 cases": a count and its noun, singular for one.
inline std::string counted(long n, const std::string& noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

void add_inspect(CLI::App& app);
void add_muscle_analysis(CLI::App& app);
void add_bench(CLI::App& app);
void add_verify(CLI::App& app);
void add_posture(CLI::App& app);
void add_study(CLI::App& app);
void add_select(CLI::App& app);
void add_robustness(CLI::App& app);
void add_calibrate(CLI::App& app);
// A case list given as `flag` ("1,8,12-16"): its errors are usage errors naming the flag and the list.
std::vector<int> parse_cases(const std::string& list, const std::string& flag, const StudyDefinition& study);
// A --case the study does not have: a usage error (exit 2) naming the option and the study file.
void check_case_option(int case_id, const StudyDefinition& study);
// A file's bytes (a study file, to copy into its results); InputError naming it when unreadable.
std::string read_text_file(const std::string& path);
void add_track(CLI::App& app);
void add_export_controller(CLI::App& app);
void add_simulate(CLI::App& app);
void add_export_model(CLI::App& app);

// A model file as load_model reads it, or the built-in seated trunk-hip model when `path` is
// empty; the reference study file, or the built-in one when `path` is empty.
Model load_model_or_builtin(const std::string& path);
StudyDefinition read_study_or_builtin(const std::string& path);

// The study file, the first argument of every command that reads one (STUDY.toml). Left out, it
// is the reference study as installed beside the binary (PREFIX/share/trunkfes/studies/), or, for
// a binary in its build tree, the checkout's studies/reference.toml.
CLI::Option* add_study_argument(CLI::App* cmd, std::string& file, const std::string& description);
// `file`, or the reference study's path when empty (InputError naming where it looked when none
// is there; the path used is said on stderr).
void resolve_study_argument(std::string& file);

}  // namespace trunkfes::cli
