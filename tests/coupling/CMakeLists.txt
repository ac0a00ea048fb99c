add_executable(femxdem_coupling_tests test_dem_material.cpp)
target_link_libraries(femxdem_coupling_tests PRIVATE femxdem::coupling doctest::doctest
                                                     femxdem_warnings)
add_test(NAME "coupling suite" COMMAND femxdem_coupling_tests)
set_tests_properties("coupling suite" PROPERTIES ENVIRONMENT
                     "OMP_NUM_THREADS=2;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# DistributedMaterial (issue 8): on one process, and under mpirun on 2 and 3 ranks (7
# points: slices of unequal sizes). One OpenMP thread per rank on the 2-core CI machine.
add_executable(femxdem_distributed_tests test_distributed_material.cpp)
target_link_libraries(femxdem_distributed_tests PRIVATE femxdem::coupling doctest::doctest
                                                        femxdem_warnings)
add_test(NAME "coupling: distributed material, 1 process" COMMAND femxdem_distributed_tests)
set_tests_properties("coupling: distributed material, 1 process" PROPERTIES ENVIRONMENT
                     "OMP_NUM_THREADS=1;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
if(FEMXDEM_ENABLE_MPI)
  foreach(np 2 3)
    add_test(NAME "coupling: distributed material, ${np} MPI ranks"
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root --bind-to none
                     -np ${np} $<TARGET_FILE:femxdem_distributed_tests>)
    set_tests_properties("coupling: distributed material, ${np} MPI ranks" PROPERTIES
                         TIMEOUT 120 ENVIRONMENT
                         "OMP_NUM_THREADS=1;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
  endforeach()
endif()
