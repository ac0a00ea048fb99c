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
RevState readRevState(const std::string& path);

} // namespace femxdem::batch
