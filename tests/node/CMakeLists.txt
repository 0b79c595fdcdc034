# Node tests: clients and decoders that are not shoal's (package.json, the
# versions pinned in package-lock.json), label node.
find_program(SHOAL_NODE NAMES node nodejs)
find_program(SHOAL_NPM npm)
if(NOT SHOAL_NODE OR NOT SHOAL_NPM)
  message(STATUS "node or npm not found (deploy/setup.sh --test installs them): the node tests will fail")
  set(SHOAL_NODE node)
  set(SHOAL_NPM npm)
endif()

# The fixture every node test requires: node_modules installed from the lock
# file, again when the lock file is newer than the installation.
add_test(NAME node:npm_ci
         COMMAND sh -c "test node_modules/.package-lock.json -nt package-lock.json || \"$0\" ci --no-audit --no-fund"
                 ${SHOAL_NPM}
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(node:npm_ci PROPERTIES LABELS node TIMEOUT 600 FIXTURES_SETUP node_modules)

# shoal_node_test(NAME <ctest name> SCRIPT <file.mjs> [ENVIRONMENT ...] [TIMEOUT s])
function(shoal_node_test)
  cmake_parse_arguments(ARG "" "NAME;SCRIPT;TIMEOUT" "ENVIRONMENT" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_test(NAME node:${ARG_NAME} COMMAND ${SHOAL_NODE} ${ARG_SCRIPT}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(node:${ARG_NAME} PROPERTIES LABELS node TIMEOUT ${ARG_TIMEOUT}
                       FIXTURES_REQUIRED node_modules ENVIRONMENT "${ARG_ENVIRONMENT}")
endfunction()

# shoal's MCAP files read by @mcap/core, indexed and streamed.
shoal_node_test(NAME read_mcap_sample SCRIPT read_mcap_sample.mjs
                ENVIRONMENT "SHOAL_MCAP_SAMPLE=$<TARGET_FILE:mcap_sample>")
