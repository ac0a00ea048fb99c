#pragma once
// Checkpoints of a run, so that one killed at any point can go on from its last converged
// step (--resume). A checkpoint is a directory DIR/checkpoint/step_NNNNN holding the state
// (state.h5: the solver, the biaxial test, the material, the options of the run) and
// complete copies of the results up to that step (results.h5, results.xdmf, curve.csv).
// It is filled under the name step_NNNNN.part and renamed when complete; rename is atomic,
// so every directory named step_NNNNN is complete, whenever the process died. The older
// checkpoints are removed after the new one is in place. Only entries named step_NNNNN or
// step_NNNNN.part are ever removed: anything else a user put into DIR/checkpoint stays.
#include "fem/Biaxial.hpp"

#include <functional>
#include <string>

namespace femxdem::io {
class Hdf5File;
}

namespace femxdem::fem {

class CheckpointDir {
public:
  explicit CheckpointDir(std::string runDir);
  // Writes checkpoint `step`: fill(dir) puts the files into dir (the .part directory);
  // beforeRename (may be empty) runs between filling and publishing (a test hook).
  void write(int step, const std::function<void(const std::string& dir)>& fill,
             const std::function<void()>& beforeRename = {});
  // Where write(step, ...) fills checkpoint `step` before publishing it: other processes
  // of the run (MPI ranks) put their files there while fill() runs.
  std::string partDir(int step) const;
  // The newest complete checkpoint directory, or "" when there is none.
  std::string latest() const;
  // Removes every checkpoint (step_NNNNN, step_NNNNN.part), then the folder if nothing else
  // is left in it: the end of a finished run.
  void clear() const;
  const std::string& root() const { return root_; }

private:
  std::string root_;
};

void writeBiaxialState(io::Hdf5File& file, const std::string& group, const BiaxialState& s);
BiaxialState readBiaxialState(const io::Hdf5File& file, const std::string& group);

} // namespace femxdem::fem
