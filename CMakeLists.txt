cmake_minimum_required(VERSION 3.25)
project(femxdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FEMXDEM_ENABLE_TESTS "Build the doctest suite" ON)
option(FEMXDEM_ENABLE_SANITIZERS "Build with AddressSanitizer and UBSan" OFF)
option(FEMXDEM_NATIVE_ARCH "Host code for this machine's CPU (-march=native): the widest SIMD \
lanes for the DEM contact pass (kernels/PairForcesSimd.hpp)" OFF)
set(FEMXDEM_KOKKOS_BACKEND "OPENMP" CACHE STRING "Kokkos backend the build must find: OPENMP or CUDA")

# The Python module (apps/python, pybind11 from Debian) for Debian's /usr/bin/python3; a
# shared object, so every library it links is built position-independent. Host backends
# only: the module is for scripting REVs and runs, the Cuda build serves long runs.
if(FEMXDEM_KOKKOS_BACKEND STREQUAL "OPENMP")
  option(FEMXDEM_ENABLE_PYTHON "Build the Python module femxdem" ON)
else()
  option(FEMXDEM_ENABLE_PYTHON "Build the Python module femxdem" OFF)
endif()
if(FEMXDEM_ENABLE_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "the Python the module is built for (Debian's, with numpy)")
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 REQUIRED CONFIG)
endif()

# Kokkos: our own build from Debian's trilinos source (cmake/bootstrap.sh), never the
# Serial-only libtrilinos-kokkos-dev. Kokkos_ROOT comes from the preset.
find_package(Kokkos 3.4 REQUIRED)
if(FEMXDEM_KOKKOS_BACKEND STREQUAL "OPENMP")
  kokkos_check(DEVICES OpenMP Serial)
elseif(FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  kokkos_check(DEVICES Cuda)
  # The GPU the build is for is the Kokkos install's: `FEMXDEM_CUDA_ARCH=AMPERE80
  # scripts/build.sh cuda` builds that Kokkos (cmake/bootstrap.sh --cuda-arch) and
  # configures with it. Checked here, so that a build never runs on a GPU it was not made for.
  set(FEMXDEM_CUDA_ARCH "HOPPER90" CACHE STRING
      "GPU architecture, Kokkos' name: TURING75, AMPERE80, AMPERE86 or HOPPER90 (sm_90)")
  if(NOT FEMXDEM_CUDA_ARCH IN_LIST Kokkos_ARCH)
    message(FATAL_ERROR "FEMXDEM_CUDA_ARCH=${FEMXDEM_CUDA_ARCH}, but the Kokkos at ${Kokkos_DIR} "
                        "is built for '${Kokkos_ARCH}'; `FEMXDEM_CUDA_ARCH=${FEMXDEM_CUDA_ARCH} "
                        "bash scripts/build.sh cuda` builds the Kokkos it needs and uses it")
  endif()
else()
  message(FATAL_ERROR "FEMXDEM_KOKKOS_BACKEND='${FEMXDEM_KOKKOS_BACKEND}': use OPENMP or CUDA")
endif()
message(STATUS "femxdem: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR}, devices: ${Kokkos_DEVICES}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 QUIET CONFIG)
find_package(doctest QUIET CONFIG)
# Gauss points over MPI ranks (issue 8): OpenMPI from Debian. Off, femxdem is one process
# (the Cuda preset: the GPU machine has no MPI runtime; one GPU needs none).
option(FEMXDEM_ENABLE_MPI "Distribute the Gauss points over MPI ranks (OpenMPI)" ON)
if(FEMXDEM_ENABLE_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()
# UMFPACK (SuiteSparse, Debian libsuitesparse-dev) as a second macro linear solver beside
# Eigen's SparseLU (fem biaxial --linear-solver umfpack; docs/performance.md measures both).
option(FEMXDEM_ENABLE_UMFPACK "Offer SuiteSparse UMFPACK as the FEM linear solver" ON)
if(FEMXDEM_ENABLE_UMFPACK)
  find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
  find_library(UMFPACK_LIBRARY umfpack REQUIRED)
  find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
  find_library(SUITESPARSE_AMD_LIBRARY amd REQUIRED)
endif()

# Host code: no contraction of a*b+c into FMA, so that results do not depend on the
# instruction set (-march=native or not) and the SIMD contact pass gives the scalar loop's
# bits (tests/dem compares them).
# -march=native only where the DEM kernels are compiled (femxdem_native): Eigen's AVX-512
# paths would change the FEM's round-off and trip GCC 12's false maybe-uninitialized warnings.
add_library(femxdem_native INTERFACE)
if(NOT FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  add_compile_options(-ffp-contract=off)
  if(FEMXDEM_NATIVE_ARCH)
    # GCC 12 warns inside its own AVX-512 intrinsics (_mm512_undefined_pd, GCC bug 105593).
    target_compile_options(femxdem_native INTERFACE -march=native -Wno-maybe-uninitialized)
  endif()
endif()

add_library(femxdem_warnings INTERFACE)
if(NOT FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  target_compile_options(femxdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                    -Wno-unknown-pragmas)
else()
  target_compile_options(femxdem_warnings INTERFACE -Wall -Wextra)
endif()
# Targets that compile the DEM kernels for the device. A host function called from device
# code compiles with only a warning under nvcc, and the kernel then does nothing at run
# time (seen on the H100: the DEM kernel took no step). There those warnings (20011, 20014)
# are errors. Not on every target: Eigen's host-device annotations trip them harmlessly.
add_library(femxdem_device_code INTERFACE)
if(FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  # -lineinfo: Nsight Compute maps its stall samples to source lines (no effect on the
  # generated code).
  target_compile_options(femxdem_device_code INTERFACE "SHELL:-Xcudafe --diag_error=20011"
                                                       "SHELL:-Xcudafe --diag_error=20014" -lineinfo)
endif()
if(FEMXDEM_ENABLE_SANITIZERS)
  target_compile_options(femxdem_warnings INTERFACE -fsanitize=address,undefined
                                                    -fno-omit-frame-pointer)
  target_link_options(femxdem_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(io)
add_subdirectory(kernels)
add_subdirectory(batch)
add_subdirectory(fem)
add_subdirectory(coupling)
add_subdirectory(apps)
if(FEMXDEM_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(perf)
include(cmake/Install.cmake)

message(STATUS "femxdem summary: backend=${FEMXDEM_KOKKOS_BACKEND} tests=${FEMXDEM_ENABLE_TESTS} "
               "sanitizers=${FEMXDEM_ENABLE_SANITIZERS} mpi=${FEMXDEM_ENABLE_MPI} "
               "umfpack=${FEMXDEM_ENABLE_UMFPACK} python=${FEMXDEM_ENABLE_PYTHON} build=${CMAKE_BUILD_TYPE}")
