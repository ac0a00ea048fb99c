#pragma once
// What this build of femxdem is: its version, the git commit it was built from (at build
// time; "-dirty" when the tree had changes) and its configuration (Kokkos backends, MPI,
// UMFPACK, build type, compiler). For --version and the provenance of result files.
#include <string>

namespace femxdem::apps {

std::string buildVersion();
std::string buildCommit();
std::string buildConfig();
// "femxdem 0.1.0 (commit ...; ...)"
std::string buildDescription();

} // namespace femxdem::apps
