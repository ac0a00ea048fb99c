#pragma once
// Subcommand registration for the femxdem executable. Each family of subcommands lives
// in its own file and registers itself on the root CLI11 app.
#include <CLI/CLI.hpp>

namespace femxdem::apps {
void addRevCommands(CLI::App& root);
void addFemCommands(CLI::App& root);
void addBenchCommands(CLI::App& root);
void addTangentCommands(CLI::App& root); // attaches `tangent` to `rev`: after addRevCommands
void addDemCommands(CLI::App& root);
} // namespace femxdem::apps
