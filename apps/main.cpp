// femxdem: two-scale FEM x DEM engine for cohesive granular materials.
#include "apps/CommandLine.hpp"
#include "coupling/Communicator.hpp"

#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  // Line by line also into a pipe or a file: a run's progress is seen as it happens.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  // Every command runs under MPI_Init (a run without mpirun is one rank); only `fem
  // biaxial` spreads its work over ranks.
  femxdem::coupling::MpiEnvironment mpi(argc, argv);
  return femxdem::apps::runCommandLine(std::vector<std::string>(argv, argv + argc));
}
