# tests/: doctest suites, run through CTest.
find_package(doctest REQUIRED CONFIG)
include(doctest)
add_subdirectory(dem)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem/CMakeLists.txt)
  add_subdirectory(fem)
endif()
add_subdirectory(cli)
add_subdirectory(coupling)
# The Python module against the executable (pytest from Debian, /usr/bin/python3).
if(FEMXDEM_ENABLE_PYTHON)
  add_test(NAME "python: the module is the command line (pytest)"
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties("python: the module is the command line (pytest)" PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FEMXDEM_EXE=$<TARGET_FILE:femxdem>;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endif()
