#include "coupling/Communicator.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#ifdef FEMXDEM_HAVE_MPI
// The C API only (OpenMPI's deprecated C++ bindings would need libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace femxdem::coupling {

#ifdef FEMXDEM_HAVE_MPI

namespace {
bool initialised() {
  int on = 0, off = 0;
  MPI_Initialized(&on);
  MPI_Finalized(&off);
  return on && !off;
}
} // namespace

MpiEnvironment::MpiEnvironment(int& argc, char**& argv) {
  // Funneled: only the main thread calls MPI (Kokkos' OpenMP threads never do).
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
}

MpiEnvironment::~MpiEnvironment() {
  if (initialised()) MPI_Finalize();
}

bool Communicator::mpiBuilt() {
  return true;
}

Communicator Communicator::world() {
  Communicator c;
  if (!initialised()) return c;
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, c.rank_, MPI_INFO_NULL, &node);
  MPI_Comm_rank(node, &c.localRank_);
  MPI_Comm_size(node, &c.localSize_);
  MPI_Comm_free(&node);
  return c;
}

void Communicator::barrier() const {
  if (size_ > 1) MPI_Barrier(MPI_COMM_WORLD);
}

void Communicator::allGatherv(const std::vector<double>& local, const std::vector<int>& counts,
                              std::vector<double>& all) const {
  if (counts.size() != static_cast<std::size_t>(size_) ||
      static_cast<std::size_t>(counts[static_cast<std::size_t>(rank_)]) != local.size())
    throw std::logic_error("Communicator::allGatherv: counts do not match the ranks");
  std::vector<int> displs(counts.size(), 0);
  std::size_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    displs[r] = static_cast<int>(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  all.resize(total);
  if (size_ == 1) {
    all = local;
    return;
  }
  MPI_Allgatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(),
                 counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
}

std::vector<std::int64_t> Communicator::allGather(const std::vector<std::int64_t>& local) const {
  if (size_ == 1) return local;
  std::vector<std::int64_t> all(local.size() * static_cast<std::size_t>(size_));
  MPI_Allgather(local.data(), static_cast<int>(local.size()), MPI_INT64_T, all.data(),
                static_cast<int>(local.size()), MPI_INT64_T, MPI_COMM_WORLD);
  return all;
}

std::string Communicator::broadcast(const std::string& text, int root) const {
  if (size_ == 1) return text;
  std::int64_t n = static_cast<std::int64_t>(text.size());
  MPI_Bcast(&n, 1, MPI_INT64_T, root, MPI_COMM_WORLD);
  std::string out = rank_ == root ? text : std::string(static_cast<std::size_t>(n), '\0');
  if (n > 0) MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
  return out;
}

void Communicator::abort(int code) const {
  if (initialised()) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else // one process

MpiEnvironment::MpiEnvironment(int&, char**&) {}
MpiEnvironment::~MpiEnvironment() = default;
bool Communicator::mpiBuilt() {
  return false;
}
Communicator Communicator::world() {
  return {};
}
void Communicator::barrier() const {}
void Communicator::allGatherv(const std::vector<double>& local, const std::vector<int>& counts,
                              std::vector<double>& all) const {
  if (counts.size() != 1 || static_cast<std::size_t>(counts[0]) != local.size())
    throw std::logic_error("Communicator::allGatherv: counts do not match the ranks");
  all = local;
}
std::vector<std::int64_t> Communicator::allGather(const std::vector<std::int64_t>& local) const {
  return local;
}
std::string Communicator::broadcast(const std::string& text, int) const {
  return text;
}
void Communicator::abort(int code) const {
  std::exit(code);
}

#endif

PointSlice pointSlice(std::size_t points, int ranks, int rank) {
  if (ranks < 1 || rank < 0 || rank >= ranks)
    throw std::invalid_argument("pointSlice: rank out of range");
  if (static_cast<std::size_t>(ranks) > points) {
    std::ostringstream m;
    m << ranks << " MPI ranks for " << points
      << " Gauss points: every rank needs at least one; run with at most " << points
      << " ranks (mpirun -np " << points << ") or a finer mesh";
    throw std::invalid_argument(m.str());
  }
  const std::size_t R = static_cast<std::size_t>(ranks), r = static_cast<std::size_t>(rank);
  const std::size_t base = points / R, extra = points % R;
  PointSlice s;
  s.begin = r * base + std::min(r, extra);
  s.end = s.begin + base + (r < extra ? 1 : 0);
  return s;
}

void agree(const Communicator& comm, const std::string& error) {
  const auto failed = comm.allGather({error.empty() ? 0 : 1});
  int first = -1, count = 0;
  for (int r = 0; r < comm.size(); ++r)
    if (failed[static_cast<std::size_t>(r)]) {
      if (first < 0) first = r;
      ++count;
    }
  if (first < 0) return;
  std::string message = comm.broadcast(error, first);
  // The same check failing everywhere is the input's fault, not one rank's: no rank named.
  if (count < comm.size())
    message =
        "rank " + std::to_string(first) + " of " + std::to_string(comm.size()) + ": " + message;
  throw ReplicatedError(message);
}

} // namespace femxdem::coupling
