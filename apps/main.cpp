// femxdem: two-scale FEM x DEM engine for cohesive granular materials.
#include "apps/Commands.hpp"

#include <Kokkos_Core.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"femxdem: FEM x DEM of cohesive granular materials (Nguyen, Combe, Caillerie, "
               "Desrues)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "femxdem 0.1.0");
  app.set_config("--config", "", "TOML file with any of the options (sections per subcommand)");
  femxdem::apps::addRevCommands(app);
  femxdem::apps::addFemCommands(app);
  femxdem::apps::addDemCommands(app);
  femxdem::apps::addBenchCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
