#pragma once
// Kokkos 3.4 checks a Cuda kernel launch only in its debug builds: a launch the device
// refuses (too many registers or too much shared memory for the block) returns without
// running and without an error. Call this after the fence that follows a launch.
#include "batch/RevBatch.hpp"

#include <string>

#ifdef KOKKOS_ENABLE_CUDA
#include <cuda_runtime.h>
#endif

namespace femxdem::batch {

inline void checkKernelLaunch(const char* kernel) {
#ifdef KOKKOS_ENABLE_CUDA
  if (const cudaError_t e = cudaGetLastError(); e != cudaSuccess)
    throw RevBatchError(std::string(kernel) +
                        ": the kernel launch failed on the GPU: " + cudaGetErrorString(e));
#else
  (void)kernel;
#endif
}

} // namespace femxdem::batch
