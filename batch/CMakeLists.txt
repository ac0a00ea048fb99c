# batch/: RevBatch owns the REV data and launches the kernels.
add_library(femxdem_batch RevBatch.cpp RevPreparation.cpp RevStateFile.cpp RevSnapshot.cpp RevTangent.cpp
                          BiaxialTest.cpp)
add_library(femxdem::batch ALIAS femxdem_batch)
target_include_directories(femxdem_batch PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(femxdem_batch PUBLIC Kokkos::kokkos femxdem::io PRIVATE femxdem_warnings femxdem_device_code femxdem_native)
