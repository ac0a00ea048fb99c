// femxdem: two-scale FEM x DEM engine for cohesive granular materials.
#include "apps/Commands.hpp"
#include "coupling/Communicator.hpp"

#include <Kokkos_Core.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

// `femxdem run FILE.toml`: the file names the command by its table, e.g. [fem.biaxial]
// or [rev.prepare], and holds its options; this becomes `femxdem --config FILE fem
// biaxial`, so CLI11's own TOML reader checks every option. Exactly one command table is
// allowed. (toml++ would parse the file, but it does not compile under nvcc, which builds
// every file of the Cuda build.)
std::vector<std::string> runArguments(const std::string& file, CLI::App& app) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open config file '" + file + "'");
  const std::regex header(R"(^\s*\[\s*([A-Za-z0-9_-]+)\.([A-Za-z0-9_-]+)\s*\]\s*(#.*)?$)");
  std::vector<std::vector<std::string>> commands;
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::smatch m;
    if (!std::regex_match(line, m, header)) continue;
    CLI::App* group = nullptr;
    try {
      group = app.get_subcommand(m[1].str());
      group->get_subcommand(m[2].str());
    } catch (const CLI::OptionNotFound&) {
      throw std::runtime_error("config '" + file + "' line " + std::to_string(lineNo) + ": [" +
                               m[1].str() + "." + m[2].str() +
                               "] is not a femxdem command (see femxdem --help)");
    }
    commands.push_back({m[1].str(), m[2].str()});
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
  // Every command runs under MPI_Init (a run without mpirun is one rank); only `fem
  // biaxial` spreads its work over ranks.
  femxdem::coupling::MpiEnvironment mpi(argc, argv);
  const auto world = femxdem::coupling::Communicator::world();
  CLI::App app{"femxdem: FEM x DEM of cohesive granular materials (Nguyen, Combe, Caillerie, "
               "Desrues)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "femxdem 0.1.0");
  app.set_config("--config", "", "TOML file with any of the options (sections per subcommand)");
  // A misspelt key in a config file is an error, not a silently ignored setting.
  app.allow_config_extras(CLI::config_extras_mode::error);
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
  if (world.size() > 1) {
    bool femBiaxial = false;
    for (std::size_t i = 1; i + 1 < args.size(); ++i)
      femBiaxial = femBiaxial || (args[i] == "fem" && args[i + 1] == "biaxial");
    if (!femBiaxial) {
      if (world.rank() == 0)
        std::fprintf(stderr,
                     "femxdem: error: %d MPI ranks: only `fem biaxial` runs over several "
                     "ranks; run this command without mpirun (or with -np 1)\n",
                     world.size());
      return 1;
    }
  }
  std::vector<char*> cargs;
  for (auto& a : args)
    cargs.push_back(a.data());
  try {
    app.parse(static_cast<int>(cargs.size()), cargs.data());
  } catch (const CLI::ConfigError& e) {
    std::fprintf(stderr,
                 "femxdem: error: config file: %s (an unknown or misspelt key; the keys are the "
                 "command's option names without '--', see its --help)\n",
                 e.what());
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
