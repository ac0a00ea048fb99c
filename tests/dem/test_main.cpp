// doctest main for the DEM suites: Kokkos is initialised once, with the number of OpenMP
// threads given by FEMXDEM_TEST_THREADS (CTest runs every case at 1 and at 2 threads).
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <Kokkos_Core.hpp>

#include <cstdlib>

int main(int argc, char** argv) {
  Kokkos::InitArguments args;
  if (const char* t = std::getenv("FEMXDEM_TEST_THREADS")) args.num_threads = std::atoi(t);
  args.disable_warnings = true;
  Kokkos::ScopeGuard kokkos(args);
  doctest::Context context(argc, argv);
  return context.run();
}
