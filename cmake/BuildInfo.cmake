# Writes OUT (a C++ header) with the source tree's git commit at build time, rewriting it
# only when it changed, so that a build records the commit it was built from without
# recompiling anything when the commit stays the same. Run by the femxdem_build_info
# target: cmake -DSRC=<source dir> -DOUT=<header> -DVERSION=<version> -DCONFIG=<build summary>
# -P BuildInfo.cmake
set(commit "unknown (not a git checkout)")
find_program(GIT git)
if(GIT)
  execute_process(COMMAND ${GIT} -C ${SRC} describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE described RESULT_VARIABLE rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND described)
    set(commit "${described}")
  endif()
endif()
set(text "#pragma once\n// Written by cmake/BuildInfo.cmake at build time.\n#define FEMXDEM_VERSION \"${VERSION}\"\n#define FEMXDEM_GIT_COMMIT \"${commit}\"\n#define FEMXDEM_BUILD_CONFIG \"${CONFIG}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
