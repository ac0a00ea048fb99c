add_executable(femxdem main.cpp cmd_rev.cpp cmd_tangent.cpp cmd_fem.cpp cmd_bench.cpp)
target_include_directories(femxdem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(femxdem PRIVATE tomlplusplus::tomlplusplus femxdem::coupling femxdem::batch femxdem::fem femxdem::io femxdem_warnings)
