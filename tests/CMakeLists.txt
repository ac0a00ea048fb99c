# tests/: doctest suites, run through CTest.
find_package(doctest REQUIRED CONFIG)
include(doctest)
add_subdirectory(dem)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem/CMakeLists.txt)
  add_subdirectory(fem)
endif()
add_subdirectory(cli)
add_subdirectory(coupling)
