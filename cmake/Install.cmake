# `cmake --install BUILD --prefix PREFIX`: the executable, the libraries with the headers of
# their API, the Python module, and a package config, so that another CMake project can
#   find_package(femxdem)  and link  femxdem::batch, femxdem::fem, femxdem::coupling, ...
# (docs/install.md). Kokkos is the one this build used (a static library): the config finds
# it where the build found it unless the consumer sets Kokkos_DIR.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(femxdem_include_dir ${CMAKE_INSTALL_INCLUDEDIR}/femxdem)
set(femxdem_libraries femxdem_io femxdem_fem femxdem_batch femxdem_coupling femxdem_kernels)
foreach(t ${femxdem_libraries})
  string(REPLACE "femxdem_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
  target_include_directories(${t} INTERFACE $<INSTALL_INTERFACE:${femxdem_include_dir}>)
endforeach()
# The build-only interface targets the static libraries link privately travel with them
# (CMake lists them, link-only, in the static libraries' link interface).
install(TARGETS ${femxdem_libraries} femxdem_warnings femxdem_native femxdem_device_code
        EXPORT femxdemTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS femxdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY batch kernels fem io coupling DESTINATION ${femxdem_include_dir}
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT femxdemTargets NAMESPACE femxdem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/femxdem)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/femxdemConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/femxdemConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/femxdem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/femxdemConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/femxdemConfig.cmake ${PROJECT_BINARY_DIR}/femxdemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/femxdem)

if(FEMXDEM_ENABLE_PYTHON)
  # PREFIX/lib/python3/dist-packages: on Debian's sys.path for PREFIX = /usr; elsewhere on
  # PYTHONPATH.
  set(FEMXDEM_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
      "where under the prefix the Python package femxdem goes")
  install(TARGETS _femxdem LIBRARY DESTINATION ${FEMXDEM_PYTHON_INSTALL_DIR}/femxdem)
  install(FILES ${PROJECT_SOURCE_DIR}/apps/python/femxdem/__init__.py
          DESTINATION ${FEMXDEM_PYTHON_INSTALL_DIR}/femxdem)
endif()
