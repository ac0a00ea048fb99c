# The command line as a library: the femxdem executable (main.cpp) and the Python module
# (apps/python) run the same commands through runCommandLine (apps/CommandLine.hpp).
add_library(femxdem_cli STATIC CommandLine.cpp cmd_rev.cpp cmd_tangent.cpp cmd_fem.cpp cmd_bench.cpp
                               cmd_dem.cpp FemRunArgs.cpp FemRunSetup.cpp FemRunOutput.cpp
                               ProblemFile.cpp BuildInfo.cpp)
target_include_directories(femxdem_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(femxdem_cli PUBLIC femxdem::coupling femxdem::batch femxdem::fem femxdem::io
                                  PRIVATE femxdem_warnings)
# `dem mohr-coulomb --png` draws with the project's script (docs/biaxial.md).
target_compile_definitions(femxdem_cli PRIVATE FEMXDEM_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
# What a result file and --version say of the build: the git commit at build time and the
# configuration (apps/BuildInfo.hpp).
string(REPLACE ";" "," femxdem_devices "${Kokkos_DEVICES}")
if(FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  string(APPEND femxdem_devices " ${FEMXDEM_CUDA_ARCH}")
endif()
set(femxdem_build_config "Kokkos ${Kokkos_VERSION} (${femxdem_devices}), MPI ${FEMXDEM_ENABLE_MPI}, UMFPACK ${FEMXDEM_ENABLE_UMFPACK}, ${CMAKE_BUILD_TYPE}, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
set(femxdem_build_info ${CMAKE_CURRENT_BINARY_DIR}/generated/FemxdemBuildInfo.hpp)
add_custom_target(femxdem_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${femxdem_build_info}
          -DVERSION=${PROJECT_VERSION}
          "-DCONFIG=${femxdem_build_config}" -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${femxdem_build_info}
  COMMENT "femxdem: the git commit of this build"
  VERBATIM)
add_dependencies(femxdem_cli femxdem_build_info)
target_include_directories(femxdem_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(femxdem main.cpp)
target_link_libraries(femxdem PRIVATE femxdem_cli femxdem_warnings)

if(FEMXDEM_ENABLE_PYTHON)
  add_subdirectory(python)
endif()
