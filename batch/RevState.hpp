#pragma once
// Host-side state of one REV: what a state file holds and what RevBatch loads and extracts.
#include "batch/RevParams.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace femxdem::batch {

// Discs one REV may hold: the pair loop's list packs a disc index in 16 bits.
constexpr int kMaxParticlesPerRev = 65535;

struct RevState {
  RevParams params;
  std::uint64_t seed = 0;
  // Cell: H = F H0, row-major (xx, xy, yx, yy), cell vectors are the columns.
  std::array<double, 4> H{1, 0, 0, 1};
  std::array<double, 4> H0{1, 0, 0, 1}; // reference (prepared) cell
  std::array<double, 4> F{1, 0, 0, 1};  // deformation gradient since preparation
  // Particles: absolute positions inside the cell, radii, fluctuating velocities, spins.
  std::vector<double> x, y, r, vx, vy, omega;
  // Contacts (pairs i < j that touch, or that carry history): force history.
  std::vector<std::int32_t> ci, cj;
  std::vector<double> fn, ft; // fn = f_el + f_c, compression positive (output only)
  std::vector<std::uint8_t> cohesive;
  // Love-Weber stress, compression positive, row-major (xx, xy, yx, yy).
  std::array<double, 4> stress{0, 0, 0, 0};
  bool prepared = false;

  int numParticles() const { return static_cast<int>(r.size()); }
};

} // namespace femxdem::batch
