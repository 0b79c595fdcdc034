# SPDX-License-Identifier: Apache-2.0
find_package(Catch2 2 REQUIRED)

# The python tests run on Debian's interpreter, the one with python3-matplotlib
# and python3-numpy (another python3 first on PATH may lack them).
set(SHOAL_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with matplotlib and numpy")
if(NOT EXISTS ${SHOAL_PYTHON})
  message(FATAL_ERROR "SHOAL_PYTHON=${SHOAL_PYTHON} not found (deploy/setup.sh installs python3)")
endif()
include(Catch)

# DDS domain ids, shared out so that ctest -j runs tests side by side without
# crosstalk: every test (or test executable) claims the ids it uses, and
# configuring stops when two claims meet. shoal_claim_domains(<first> <count>
# <owner>) claims first..first+count-1 (within 0-230, where DDS Security's
# documents end).
function(shoal_claim_domains first count owner)
  math(EXPR last "${first} + ${count} - 1")
  if(first LESS 0 OR count LESS 1 OR last GREATER 230)
    message(FATAL_ERROR "${owner}: DDS domains ${first}-${last} are not within 0-230")
  endif()
  foreach(d RANGE ${first} ${last})
    get_property(prev GLOBAL PROPERTY SHOAL_DOMAIN_${d})
    if(prev)
      message(FATAL_ERROR "DDS domain ${d}: claimed by ${prev} and by ${owner}")
    endif()
    set_property(GLOBAL PROPERTY SHOAL_DOMAIN_${d} "${owner}")
  endforeach()
endfunction()
# The launcher picks one of these when no --domain is given
# (AUTO_DOMAINS in deploy/shoal_deploy/constants.py), so a run started by
# hand never meets a test's.
shoal_claim_domains(1 99 "the launcher's automatic domains")

# One Catch2 executable per library, mirroring common/<lib>.
function(shoal_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain ${ARG_LIBS})
  shoal_target_defaults(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES LABELS unit)
endfunction()

add_subdirectory(model)
add_subdirectory(channel)
add_subdirectory(control)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(alloc)
add_subdirectory(dds)
add_subdirectory(view)
add_subdirectory(mcap)
add_subdirectory(node)
add_subdirectory(system)

# The figures scripts (python3-matplotlib) on synthetic run folders, the
# swarm generator and the sweep's grid. About 45 s of CPU, most of it drawing
# figures; beside the unit tests (ctest -j) on a busy 2-core machine it took
# over 120 s of wall time, hence the margin.
add_test(NAME scripts:deploy_scripts
         COMMAND ${SHOAL_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/scripts -v)
set_tests_properties(scripts:deploy_scripts PROPERTIES LABELS scripts TIMEOUT 300
                     ENVIRONMENT "SHOAL_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
add_subdirectory(bench)

# The scenario loader under libFuzzer for 60 s, in a clang build of its own
# (<build>/fuzz); any crash, sanitizer finding, stray exception or hang fails.
add_test(NAME fuzz:scenario_loader COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/fuzz.sh 60)
set_tests_properties(fuzz:scenario_loader PROPERTIES LABELS fuzz TIMEOUT 900
                     ENVIRONMENT "SHOAL_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
