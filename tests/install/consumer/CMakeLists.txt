# A C++ project of a user that builds on femxdem: found through its package config.
cmake_minimum_required(VERSION 3.25)
project(femxdem_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(femxdem 0.1 REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE femxdem::batch)
