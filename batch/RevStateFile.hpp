#pragma once
// REV state files (HDF5), layout documented in docs/rev-file-format.md and kept stable:
//   /cell/H, /cell/H0, /cell/F   2x2 row-major
//   /particles/{x,y,r}           current absolute positions inside the cell, radii
//   /particles/{vx,vy,omega}     fluctuating velocities and spins
//   /contacts/{i,j,fn,ft,cohesive}  fn = f_el + f_c, compression positive
//   /stress                      (sigma_xx, sigma_yy, sigma_xy), Love-Weber, compression +
//   /stress_full                 (xx, xy, yx, yy)
//   attributes of /: sigma0 kn kt mu fc seed, plus kappa kn_kt pstar radius_ratio density
//   mean_diameter prepared format_version
#include "batch/RevState.hpp"

#include <string>

namespace femxdem::batch {

void writeRevState(const std::string& path, const RevState& state);
// Reads and validates (validateRevState) a REV file; throws RevBatchError or io::Hdf5Error
// naming the file, the dataset or attribute and what is wrong with it.
RevState readRevState(const std::string& path);
// Every index, size, parameter and invariant of a REV a file gave (path names it in the
// messages): positive parameters, finite cell matrices with det > 0, one finite velocity
// per disc, contacts between two distinct discs, no overlap beyond what equilibrium
// allows (validatePacking).
void validateRevState(const RevState& state, const std::string& path);

} // namespace femxdem::batch
