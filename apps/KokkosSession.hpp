#pragma once
// Kokkos lifetime for one subcommand, with the thread count the user asked for and, on a
// GPU build, the device of this MPI rank.
#include <Kokkos_Core.hpp>

namespace femxdem::apps {

class KokkosSession {
public:
  // device >= 0: the GPU to use (Cuda builds; ignored by host backends). One rank per GPU:
  // fem biaxial passes localRank % GPUs of the node (docs/parallel.md).
  explicit KokkosSession(int threads, int device = -1) {
    Kokkos::InitArguments args;
    if (threads > 0) args.num_threads = threads;
    if (device >= 0) args.device_id = device;
    args.disable_warnings = true;
    Kokkos::initialize(args);
  }
  ~KokkosSession() { Kokkos::finalize(); }
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;
};

} // namespace femxdem::apps
