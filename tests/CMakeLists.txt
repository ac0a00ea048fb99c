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
# cmake --install, then a C++ project that finds the package and the Python module from the
# prefix (tests/install).
add_test(NAME "install: the prefix serves a C++ project and Python"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install ${FEMXDEM_ENABLE_PYTHON})
set_tests_properties("install: the prefix serves a C++ project and Python" PROPERTIES
                     ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
