add_executable(femxdem main.cpp cmd_rev.cpp cmd_fem.cpp)
target_include_directories(femxdem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(femxdem PRIVATE Kokkos::kokkos femxdem::io femxdem::fem femxdem_warnings)
