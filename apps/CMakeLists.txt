add_executable(femxdem main.cpp cmd_rev.cpp cmd_tangent.cpp cmd_fem.cpp cmd_bench.cpp cmd_dem.cpp
                       FemRunArgs.cpp FemRunSetup.cpp FemRunOutput.cpp ProblemFile.cpp)
target_include_directories(femxdem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(femxdem PRIVATE femxdem::coupling femxdem::batch
                                      femxdem::fem femxdem::io femxdem_warnings)
# `dem mohr-coulomb --png` draws with the project's script (docs/biaxial.md).
target_compile_definitions(femxdem PRIVATE FEMXDEM_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
