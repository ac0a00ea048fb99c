# kernels/: header-only device functions on one contact, particle or cell.
add_library(femxdem_kernels INTERFACE)
add_library(femxdem::kernels ALIAS femxdem_kernels)
target_include_directories(femxdem_kernels INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(femxdem_kernels INTERFACE Kokkos::kokkos)
