add_executable(femxdem_coupling_tests test_dem_material.cpp)
target_link_libraries(femxdem_coupling_tests PRIVATE femxdem::coupling doctest::doctest
                                                     femxdem_warnings)
add_test(NAME "coupling suite" COMMAND femxdem_coupling_tests)
set_tests_properties("coupling suite" PROPERTIES ENVIRONMENT
                     "OMP_NUM_THREADS=2;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
