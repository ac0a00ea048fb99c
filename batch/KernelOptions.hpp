#pragma once
// The DEM kernel's variants and tuning knobs (batch/DemAdvanceKernel.hpp), as the caller
// chooses them: DemControls::kernel, which the command line sets with `--kernel NAME=VALUE`
// (apps/DemOptions.hpp; `kernel = ["NAME=VALUE"]` in a TOML config). The defaults are each
// backend's measured fastest (docs/performance.md); the others stay for benchmarks and for
// the tests that compare the variants. None changes the physics; on the host none changes
// a bit, so they are not among the settings a checkpoint records.
namespace femxdem::batch {

struct KernelOptions {
  // The contact loop's work split: threads over the listed pairs (1, the Cuda default) or
  // over the discs (0, the host's). -1: the backend's default.
  int pairLoop = -1;
  // Host: the contact and motion passes in SIMD lanes (0: the scalar loop, the same bits).
  int hostSimd = 1;
  // Host SIMD pass: the pairs from the compact pair arrays (0: a walk over the discs'
  // contact slots, the same bits).
  int hostCompactPairs = 1;
  // Capacity of the compact pair arrays, pairs per disc of the REV (a REV that lists more
  // runs the disc loop until its next rebuild).
  int pairsPerDisc = 8;
  // Cuda: the discs' force sums in fixed point (1, default) or by fp64 atomics (0).
  int fixedForces = -1;
  // Cuda, with fp64 atomics: warp sums of disc i's shares (-1: on there, off otherwise).
  int warpSums = -1;
  // Cuda warp sums in as many shuffle rounds as the warp's longest run of equal i (1).
  int warpSumsEarlyStop = 0;
  int cudaTeamSize = 128;      // threads per REV, a multiple of 32 in [32, 1024]
  int cudaMinBlocks = 4;       // launch bounds: resident blocks per SM (0: free, else 2..6)
  int cudaSharedCarveout = -1; // % of on-chip memory as shared (-1: fitted, 0: Kokkos')
  int cudaGlobalScratch = 0;   // 1: the REVs' particles in global scratch even where they fit
};

} // namespace femxdem::batch
