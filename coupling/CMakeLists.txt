# coupling/: the FEM x DEM material, the only code that sees both fem/ and batch/; and the
# MPI layer that spreads the Gauss points over ranks (Communicator, DistributedMaterial).
add_library(femxdem_coupling DemMaterial.cpp DistributedMaterial.cpp Communicator.cpp)
add_library(femxdem::coupling ALIAS femxdem_coupling)
target_include_directories(femxdem_coupling PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(femxdem_coupling PUBLIC femxdem::batch femxdem::fem PRIVATE femxdem_warnings)
if(FEMXDEM_ENABLE_MPI)
  # Only Communicator.cpp includes mpi.h; the headers stay free of MPI types.
  target_compile_definitions(femxdem_coupling PRIVATE FEMXDEM_HAVE_MPI=1)
  target_link_libraries(femxdem_coupling PRIVATE MPI::MPI_C)
endif()
