// The command line is thin: each command parses its options and calls the engine.
#pragma once
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <trunkfes/model/model.hpp>

namespace trunkfes::cli {

// A command line that names something it cannot mean (a duplicate case id, a
// flag contradicting the file): exit status 2, like CLI11's own parse errors.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Reads a model file and adds to its warnings the muscles that do nothing at its default pose
// (default_pose_muscle_warnings): what every command that uses a model's muscles loads.
Model load_model(const std::string& path);

// The model's load warnings (skipped elements, degenerate muscles) on stderr,
// each as "trunkfes: warning: ...".
void print_model_warnings(const std::vector<std::string>& warnings);

void add_inspect(CLI::App& app);
void add_muscle_analysis(CLI::App& app);
void add_bench(CLI::App& app);
void add_verify(CLI::App& app);
void add_posture(CLI::App& app);
void add_study(CLI::App& app);
void add_track(CLI::App& app);
void add_export_model(CLI::App& app);

// The project's own seated trunk-hip model.
std::string builtin_model_path();
std::string builtin_study_path();  // studies/reference.toml

}  // namespace trunkfes::cli
