add_executable(femxdem_dem_tests test_main.cpp test_contact_law.cpp test_rev_batch.cpp
                                 test_rev_physics.cpp test_preparation.cpp test_tangents.cpp
                                 test_biaxial.cpp test_fixed_point_sum.cpp)
target_link_libraries(femxdem_dem_tests PRIVATE femxdem::batch femxdem::kernels doctest::doctest
                                                femxdem_warnings femxdem_device_code)
target_include_directories(femxdem_dem_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The SIMD pass's record loads, compiled for the DEM kernels' instruction set (femxdem_native)
# so that the test takes the vector paths the batch library runs.
add_library(femxdem_dem_tests_native OBJECT test_disc_records.cpp)
target_link_libraries(femxdem_dem_tests_native PRIVATE femxdem::kernels doctest::doctest
                                                       femxdem_warnings femxdem_native)
target_sources(femxdem_dem_tests PRIVATE $<TARGET_OBJECTS:femxdem_dem_tests_native>)
# Each case on its own at 2 OpenMP threads; the whole suite once more at 1 thread: a race
# or a thread-count dependence shows as a difference between the two.
# Discovery runs the binary at build time: not possible for a Cuda build on a machine
# without a GPU, where the suite is one CTest test.
if(FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  add_test(NAME "dem suite" COMMAND femxdem_dem_tests)
else()
  doctest_discover_tests(femxdem_dem_tests
                         PROPERTIES ENVIRONMENT "FEMXDEM_TEST_THREADS=2;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endif()
add_test(NAME "dem suite [threads=1]" COMMAND femxdem_dem_tests)
set_tests_properties("dem suite [threads=1]" PROPERTIES ENVIRONMENT
                     "FEMXDEM_TEST_THREADS=1;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
