# coupling/: the FEM x DEM material, the only code that sees both fem/ and batch/.
add_library(femxdem_coupling DemMaterial.cpp)
add_library(femxdem::coupling ALIAS femxdem_coupling)
target_include_directories(femxdem_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(femxdem_coupling PUBLIC femxdem::batch femxdem::fem PRIVATE femxdem_warnings)
