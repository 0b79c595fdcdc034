# SPDX-License-Identifier: Apache-2.0
# shoal_cli: the command-line conventions every executable shares (--version,
# exit status 2 for a bad command line) and what it was built from.
set(SHOAL_GIT_COMMIT "" CACHE STRING
    "The git commit to report when the tree is not a git checkout (e.g. a container build)")
set(build_info ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
# Runs at every build; rewrites build_info.cpp only when the commit changed.
add_custom_target(shoal_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${build_info}
          -DCOMMIT=${SHOAL_GIT_COMMIT} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${build_info}
  COMMENT "Checking the git commit of the tree"
  VERBATIM)
add_library(shoal_cli STATIC command_line.cpp ${build_info})
add_dependencies(shoal_cli shoal_build_info)
target_include_directories(shoal_cli PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_compile_definitions(shoal_cli PRIVATE SHOAL_VERSION="${PROJECT_VERSION}")
target_link_libraries(shoal_cli PUBLIC CLI11::CLI11 PRIVATE fmt::fmt)
shoal_target_defaults(shoal_cli)
