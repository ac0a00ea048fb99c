# FEM layer tests (no Kokkos): one doctest executable, each TEST_CASE a CTest test.
add_executable(test_fem
  main.cpp
  test_material.cpp
  test_mesh.cpp
  test_patch_biaxial.cpp
  test_convergence.cpp
  test_newton.cpp
  test_output.cpp)
target_link_libraries(test_fem PRIVATE femxdem::fem femxdem::io doctest::doctest femxdem_warnings)
target_compile_definitions(test_fem PRIVATE
  FEMXDEM_MESH_DIR="${PROJECT_SOURCE_DIR}/meshes"
  FEMXDEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
doctest_discover_tests(test_fem TEST_PREFIX "fem: ")
