#pragma once
// Kokkos lifetime for one subcommand, with the thread count the user asked for.
#include <Kokkos_Core.hpp>

namespace femxdem::apps {

class KokkosSession {
public:
  explicit KokkosSession(int threads) {
    Kokkos::InitArguments args;
    if (threads > 0) args.num_threads = threads;
    args.disable_warnings = true;
    Kokkos::initialize(args);
  }
  ~KokkosSession() { Kokkos::finalize(); }
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;
};

} // namespace femxdem::apps
