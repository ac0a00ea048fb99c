#pragma once
// Kokkos lifetime for one subcommand, with the thread count the user asked for and, on a
// GPU build, the device of this MPI rank.
#include <Kokkos_Core.hpp>

namespace femxdem::apps {

class KokkosSession {
public:
  // device >= 0: the GPU to use (Cuda builds; ignored by host backends). One rank per GPU:
  // fem biaxial passes localRank % GPUs of the node (docs/parallel.md).
  // Where Kokkos is open already (the Python module opens it once for the process, with its
  // own thread count), it is used as it is and left open.
  explicit KokkosSession(int threads, int device = -1) : owner_(!Kokkos::is_initialized()) {
    if (!owner_) return;
    Kokkos::InitArguments args;
    if (threads > 0) args.num_threads = threads;
    if (device >= 0) args.device_id = device;
    args.disable_warnings = true;
    Kokkos::initialize(args);
  }
  ~KokkosSession() {
    if (owner_) Kokkos::finalize();
  }
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;

private:
  bool owner_;
};

} // namespace femxdem::apps
