# fem/: Q8 finite-strain FEM; never sees a particle (no Kokkos here: it only needs Eigen).
add_library(femxdem_fem
  Material.cpp
  InitialStress.cpp
  CompositeMaterial.cpp
  AnalyticMaterials.cpp
  Kinematics.cpp
  Mesh.cpp
  Gmsh.cpp
  Solver.cpp
  Problem.cpp
  Biaxial.cpp
  Output.cpp
  Checkpoint.cpp)
add_library(femxdem::fem ALIAS femxdem_fem)
target_include_directories(femxdem_fem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(femxdem_fem PUBLIC Eigen3::Eigen PRIVATE femxdem::io femxdem_warnings)
if(FEMXDEM_ENABLE_UMFPACK)
  target_compile_definitions(femxdem_fem PRIVATE FEMXDEM_HAVE_UMFPACK=1)
  target_include_directories(femxdem_fem SYSTEM PRIVATE ${UMFPACK_INCLUDE_DIR})
  target_link_libraries(femxdem_fem PRIVATE ${UMFPACK_LIBRARY} ${SUITESPARSE_AMD_LIBRARY}
                                            ${SUITESPARSECONFIG_LIBRARY})
endif()
