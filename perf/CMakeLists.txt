# perf/: benchmarks and studies. Each benchmark is also registered as a small CTest smoke
# test, so that a benchmark that no longer runs fails the suite.
if(FEMXDEM_ENABLE_TESTS)
  add_test(NAME "perf smoke: bench rev"
           COMMAND femxdem bench rev --batch 3 --particles 40 --steps 50 --repeats 1 --threads 2)
  set_tests_properties("perf smoke: bench rev" PROPERTIES
                       PASS_REGULAR_EXPRESSION "particle_steps_per_s=[0-9.]+e[+-][0-9]+"
                       ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
  # The sheared state of issue 7: a biaxial compression to 2 % before the timed steps.
  add_test(NAME "perf smoke: bench rev --state sheared"
           COMMAND femxdem bench rev --batch 2 --particles 100 --steps 50 --repeats 1
                   --threads 2 --state sheared)
  set_tests_properties("perf smoke: bench rev --state sheared" PROPERTIES
                       PASS_REGULAR_EXPRESSION "state sheared.*particle_steps_per_s=[0-9.]+e[+-][0-9]+"
                       ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
  # Benchmark 2, the REV evaluations of coupled steps: one short step of 3 evaluations.
  add_test(NAME "perf smoke: bench fem"
           COMMAND femxdem bench fem --points 4 --particles 40 --steps 1 --iterations 3
                   --threads 2)
  set_tests_properties("perf smoke: bench fem" PROPERTIES
                       PASS_REGULAR_EXPRESSION "3 evaluations.*particle_steps_per_s=[0-9.]+e[+-][0-9]+.*fixed_fraction=0[.][0-9]+"
                       ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endif()

# Accuracy and cost of the REV tangents along a biaxial path (docs/tangents.md).
add_executable(tangent_study tangent_study.cpp)
target_link_libraries(tangent_study PRIVATE femxdem::batch femxdem_warnings)

# The macro linear solve against the mesh size (issue 8; perf/solver_scaling.sh).
add_executable(solver_scaling solver_scaling.cpp)
target_link_libraries(solver_scaling PRIVATE femxdem::fem femxdem_warnings)
if(FEMXDEM_ENABLE_TESTS)
  # Both solvers on a small mesh: the same curve to round-off (different pivoting).
  add_test(NAME "perf smoke: solver_scaling" COMMAND solver_scaling 4x8 eigen-lu 1)
  set_tests_properties("perf smoke: solver_scaling" PROPERTIES
                       PASS_REGULAR_EXPRESSION "4x8,32,128,[0-9]+,[0-9]+,eigen-lu,[1-9]")
endif()

# The host SIMD pass's disc loads against the alternatives (docs/performance.md, "Disc records
# instead of gathers"), compiled like the DEM kernels (femxdem_native). Smoke test: one short
# round, the five variants' sums agree; skipped (77) where the CPU has no AVX-512.
if(NOT FEMXDEM_KOKKOS_BACKEND STREQUAL "CUDA")
  add_executable(disc_loads disc_loads.cpp)
  target_link_libraries(disc_loads PRIVATE femxdem::kernels femxdem_warnings femxdem_native)
  # GCC 12 warns inside its own AVX-512 intrinsics (_mm512_undefined_pd, GCC bug 105593).
  target_compile_options(disc_loads PRIVATE -Wno-uninitialized)
  if(FEMXDEM_ENABLE_TESTS)
    add_test(NAME "perf smoke: disc_loads" COMMAND disc_loads 1 50)
    set_tests_properties("perf smoke: disc_loads" PROPERTIES PASS_REGULAR_EXPRESSION "sums agree"
                         SKIP_RETURN_CODE 77)
  endif()
endif()
