// The command line is thin: each command parses its options and calls the engine.
#pragma once
#include <CLI/CLI.hpp>

namespace trunkfes::cli {

void add_inspect(CLI::App& app);
void add_muscle_analysis(CLI::App& app);
void add_bench(CLI::App& app);


}  // namespace trunkfes::cli
