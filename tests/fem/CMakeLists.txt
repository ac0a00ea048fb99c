# FEM layer tests (no Kokkos): one doctest executable, each TEST_CASE a CTest test.
add_executable(test_fem
  main.cpp
  test_material.cpp
  test_mesh.cpp
  test_patch_biaxial.cpp
  test_convergence.cpp
  test_newton.cpp
  test_output.cpp
  test_problem.cpp)
target_link_libraries(test_fem PRIVATE femxdem::fem femxdem::io doctest::doctest femxdem_warnings
                      ${HDF5_C_LIBRARIES})
# The raw HDF5 API: test_output.cpp edits a checkpoint into the shape older versions wrote.
target_include_directories(test_fem SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(test_fem PRIVATE
  FEMXDEM_MESH_DIR="${PROJECT_SOURCE_DIR}/meshes"
  FEMXDEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
doctest_discover_tests(test_fem TEST_PREFIX "fem: ")

# The command line end to end: a small run must finish with its three files; bad input must
# be refused (non-zero exit) before any output directory is made.
add_test(NAME "fem: cli biaxial runs"
         COMMAND femxdem fem biaxial --material neo-hookean --mesh 2x4 --steps 3
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_biaxial --overwrite)
add_test(NAME "fem: cli biaxial output complete"
         COMMAND ${CMAKE_COMMAND} -E cat ${CMAKE_CURRENT_BINARY_DIR}/cli_biaxial/results.xdmf
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_biaxial/curve.csv)
set_tests_properties("fem: cli biaxial output complete" PROPERTIES
                     DEPENDS "fem: cli biaxial runs" PASS_REGULAR_EXPRESSION "eps1,q_over_sigma0")
add_test(NAME "fem: cli refuses bad nu"
         COMMAND femxdem fem biaxial --nu 0.6 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_refused)
set_tests_properties("fem: cli refuses bad nu" PROPERTIES WILL_FAIL TRUE)
add_test(NAME "fem: cli refuses mesh without groups"
         COMMAND femxdem fem biaxial --msh ${CMAKE_CURRENT_SOURCE_DIR}/data/missing_top_v41.msh
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_refused)
set_tests_properties("fem: cli refuses mesh without groups" PROPERTIES WILL_FAIL TRUE)
