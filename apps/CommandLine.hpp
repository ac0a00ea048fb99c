#pragma once
// The femxdem command line as a function: what `femxdem ARGS...` does, in this process,
// with MPI and Kokkos as the caller has set them up (a command opens Kokkos itself unless
// it is open already, apps/KokkosSession.hpp).
#include <string>
#include <vector>

namespace femxdem::apps {

// args[0] is the program name. Returns the exit code (docs/errors.md: 0, 1 a command's
// error, 2 the command line or config file); errors are printed on stderr as the
// executable prints them.
int runCommandLine(std::vector<std::string> args);

} // namespace femxdem::apps
