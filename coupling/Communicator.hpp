#pragma once
// The MPI layer of femxdem (issue 8): the world communicator, and the few collectives the
// distributed material and the command line need. No MPI type appears here, so that the
// rest of the code compiles without mpi.h; built without MPI (FEMXDEM_ENABLE_MPI=OFF, the
// Cuda preset) the world is one process and every collective is the identity.
//
// Error policy: MPI's default handler on MPI_COMM_WORLD (errors are fatal: the job aborts)
// is kept, so a failed MPI call never returns into code that would wait on it. A rank
// whose error the others cannot know about ends the job with abort(), never by returning
// from main while the others wait in a collective.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::coupling {

// An error every rank raised at the same point with the same message (a setup check, a
// failure agreed through a collective): each rank may return from main with it, no abort
// is needed, and one rank (0) prints it.
class ReplicatedError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// MPI_Init / MPI_Finalize for the process (main()); without MPI it does nothing.
class MpiEnvironment {
public:
  MpiEnvironment(int& argc, char**& argv);
  ~MpiEnvironment();
  MpiEnvironment(const MpiEnvironment&) = delete;
  MpiEnvironment& operator=(const MpiEnvironment&) = delete;
};

class Communicator {
public:
  // MPI_COMM_WORLD (after MpiEnvironment); one process when MPI is not built or not
  // initialised.
  static Communicator world();
  static bool mpiBuilt();

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank among the ranks of the same node (MPI_Comm_split_type shared memory), and their
  // number: rank <-> GPU mapping (device = localRank % GPUs of the node).
  int localRank() const { return localRank_; }
  int localSize() const { return localSize_; }

  void barrier() const;
  // Every rank gives `local` (counts[rank] values); all get the concatenation in rank
  // order (MPI_Allgatherv). The values arrive bit for bit.
  void allGatherv(const std::vector<double>& local, const std::vector<int>& counts,
                  std::vector<double>& all) const;
  // Every rank gives the same number of values; all get size() * local.size() values.
  std::vector<std::int64_t> allGather(const std::vector<std::int64_t>& local) const;
  // `text` of rank root, on every rank.
  std::string broadcast(const std::string& text, int root) const;
  // Ends every rank of the job (MPI_Abort); exit(code) without MPI.
  [[noreturn]] void abort(int code) const;

private:
  int rank_ = 0, size_ = 1, localRank_ = 0, localSize_ = 1;
};

// A contiguous range [begin, end) of Gauss points.
struct PointSlice {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

// Rank r's slice of `points` Gauss points over `ranks` ranks: contiguous, in rank order,
// sizes differing by at most one (the first points % ranks ranks take one more). Throws
// invalid_argument when there are more ranks than points.
PointSlice pointSlice(std::size_t points, int ranks, int rank);

// Setup that every rank runs (argument checks, files, mesh, REVs): call agree() with the
// error this rank met, if any ("" for none). If any rank met one, every rank gets a
// ReplicatedError carrying the message of the lowest such rank (prefixed with that rank
// when the job has several), so the job stops cleanly with one message and no rank
// waits. Every rank must call it, at the same point.
void agree(const Communicator& comm, const std::string& error);

} // namespace femxdem::coupling
