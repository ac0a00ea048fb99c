// femxdem: two-scale FEM x DEM engine for cohesive granular materials.
#include "apps/Commands.hpp"

#include <Kokkos_Core.hpp>
#include <toml++/toml.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

// `femxdem run FILE.toml`: the file names the command by its table, e.g. [fem.biaxial]
// or [rev.prepare], and holds its options; this becomes `femxdem --config FILE fem
// biaxial`. Exactly one command table is allowed.
std::vector<std::string> runArguments(const std::string& file, const CLI::App& app) {
  toml::table t;
  try {
    t = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error("config '" + file + "': " + std::string(e.description()) +
                             " at line " + std::to_string(e.source().begin.line));
  }
  std::vector<std::vector<std::string>> commands;
  for (const auto& [group, node] : t) {
    const auto* sub = node.as_table();
    if (!sub) continue;
    const CLI::App* g = nullptr;
    try {
      g = const_cast<CLI::App&>(app).get_subcommand(std::string(group.str()));
    } catch (const CLI::OptionNotFound&) {
      throw std::runtime_error("config '" + file + "': [" + std::string(group.str()) +
                               "] is not a femxdem command (see femxdem --help)");
    }
    for (const auto& [name, value] : *sub)
      if (value.is_table()) commands.push_back({std::string(group.str()), std::string(name.str())});
    (void)g;
  }
  if (commands.size() != 1)
    throw std::runtime_error("config '" + file +
                             "' must hold exactly one command table such as "
                             "[fem.biaxial] or [rev.prepare]; it holds " +
                             std::to_string(commands.size()));
  return {"femxdem", "--config", file, commands[0][0], commands[0][1]};
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"femxdem: FEM x DEM of cohesive granular materials (Nguyen, Combe, Caillerie, "
               "Desrues)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "femxdem 0.1.0");
  app.set_config("--config", "", "TOML file with any of the options (sections per subcommand)");
  femxdem::apps::addRevCommands(app);
  femxdem::apps::addTangentCommands(app);
  femxdem::apps::addFemCommands(app);
  femxdem::apps::addDemCommands(app);
  femxdem::apps::addBenchCommands(app);
  app.add_subcommand("run", "run the command a TOML file describes: femxdem run FILE.toml")
      ->allow_extras();
  std::vector<std::string> args(argv, argv + argc);
  if (argc >= 2 && args[1] == "run") {
    if (argc != 3) {
      std::fprintf(stderr, "femxdem run: usage: femxdem run FILE.toml\n");
      return 2;
    }
    try {
      args = runArguments(args[2], app);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "femxdem run: error: %s\n", e.what());
      return 1;
    }
  }
  std::vector<char*> cargs;
  for (auto& a : args)
    cargs.push_back(a.data());
  try {
    app.parse(static_cast<int>(cargs.size()), cargs.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
