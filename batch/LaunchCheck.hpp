#pragma once
// Kokkos 3.4 checks a Cuda kernel launch only in its debug builds: a launch the device
// refuses (too many registers or too much shared memory for the block) returns without
// running and without an error. Call this after the fence that follows a launch.
#include "batch/RevBatch.hpp"

#include <Kokkos_Core.hpp>

#include <cstddef>
#include <string>
#include <type_traits>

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

// Cuda: the share of an SM's on-chip memory that a kernel's launches keep as shared memory
// (the rest is L1 cache), in percent of the largest shared memory; a hint the driver
// rounds up to a supported split (H100: 0, 8, 16, 32, 64, 100, 132, 164, 196 or 228 KB).
// Kokkos 3.4 asks for the most shared memory for every kernel that uses team scratch
// (cudaFuncCachePreferShared), which leaves the L1 at 28 KB on an H100. Policy and Functor
// name the kernel of Kokkos::parallel_for(policy, functor). percent < 0: the smallest
// share that still holds as many blocks as the kernel's registers and the largest shared
// memory allow, each with `dynamicBytes` of dynamic shared memory (Kokkos: the team
// scratch plus 8 (team size + 2) bytes of its own) and the driver's reserve; returns the
// percentage set.
template <class Policy, class Functor>
int setSharedMemoryCarveout(int percent, int teamSize = 0, std::size_t dynamicBytes = 0) {
#ifdef KOKKOS_ENABLE_CUDA
  if constexpr (std::is_same<typename Policy::execution_space, Kokkos::Cuda>::value) {
    using Driver = Kokkos::Impl::ParallelFor<Functor, Policy, Kokkos::Cuda>;
    using Func = Kokkos::Impl::CudaParallelLaunchKernelFunc<
        Driver, typename Policy::launch_bounds,
        Kokkos::Impl::DeduceCudaLaunchMechanism<Driver>::launch_mechanism>;
    const void* func = reinterpret_cast<const void*>(Func::get_kernel_func());
    const auto check = [](cudaError_t e) {
      if (e != cudaSuccess)
        throw RevBatchError(std::string("shared-memory carveout of the DEM kernel: ") +
                            cudaGetErrorString(e));
    };
    if (percent < 0) {
      check(cudaFuncSetAttribute(func, cudaFuncAttributePreferredSharedMemoryCarveout,
                                 cudaSharedmemCarveoutMaxShared));
      int blocks = 0, device = 0, perSm = 0, reserved = 0;
      check(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&blocks, func, teamSize, dynamicBytes));
      cudaFuncAttributes attr;
      check(cudaFuncGetAttributes(&attr, func));
      check(cudaGetDevice(&device));
      check(cudaDeviceGetAttribute(&perSm, cudaDevAttrMaxSharedMemoryPerMultiprocessor, device));
      check(cudaDeviceGetAttribute(&reserved, cudaDevAttrReservedSharedMemoryPerBlock, device));
      const std::size_t need =
          static_cast<std::size_t>(blocks) * (attr.sharedSizeBytes + dynamicBytes + reserved);
      percent = perSm > 0 ? static_cast<int>((100 * need + perSm - 1) / perSm) : 100;
      percent = percent < 1 ? 1 : (percent > 100 ? 100 : percent);
    }
    check(cudaFuncSetAttribute(func, cudaFuncAttributePreferredSharedMemoryCarveout, percent));
    return percent;
  }
#endif
  (void)teamSize, (void)dynamicBytes;
  return percent;
}

} // namespace femxdem::batch
