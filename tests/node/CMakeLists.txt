# SPDX-License-Identifier: Apache-2.0
# Node tests (tests/node): clients and decoders that are not shoal's, pinned
# in package-lock.json and installed by `npm ci` into tests/node/node_modules
# (a ctest fixture, so that every ctest run tests what the lock file says).
find_program(SHOAL_NODE node)
find_program(SHOAL_NPM npm)
if(NOT SHOAL_NODE OR NOT SHOAL_NPM)
  message(STATUS "tests/node: node or npm not found (deploy/setup.sh --test installs them): "
                 "the node tests are not registered")
  return()
endif()

# npm ci again only when the lock file is newer than the installation.
add_test(NAME node_modules_install
         COMMAND sh -c "test node_modules/.package-lock.json -nt package-lock.json || \"$0\" ci --no-audit --no-fund"
                 ${SHOAL_NPM}
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(node_modules_install PROPERTIES FIXTURES_SETUP node_modules LABELS node
                     TIMEOUT 300)

# shoal-view's built-in page (agents/view/web) in Debian's chromium against a
# fake viewer on the reference Foxglove WebSocket server; leaves a screenshot
# of the map in the build folder. The test's own budget (100 s) is below
# ctest's time-out so that it fails with its own message.
add_test(NAME node:page_fake_server
         COMMAND ${SHOAL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/page_fake_server.mjs
                 --screenshot ${CMAKE_CURRENT_BINARY_DIR}/page_fake_server.png)
set_tests_properties(node:page_fake_server PROPERTIES
  FIXTURES_REQUIRED node_modules
  LABELS node
  TIMEOUT 120
  ENVIRONMENT "SHOAL_VIEW_WEB_DIR=${PROJECT_SOURCE_DIR}/agents/view/web;SHOAL_NODE_TEST_TIMEOUT_MS=100000")

# The Foxglove WebSocket server (agents/view/foxglove_server) through its
# probe (tests/view/foxglove_probe.cpp): node:ws_client, node:ws_malformed,
# node:ws_port_in_use, node:ws_http.
foreach(test ws_client ws_malformed ws_port_in_use ws_http)
  add_test(NAME node:${test} COMMAND ${SHOAL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${test}.mjs)
  set_tests_properties(node:${test} PROPERTIES
    LABELS node
    FIXTURES_REQUIRED node_modules
    TIMEOUT 180
    ENVIRONMENT "SHOAL_FOXGLOVE_PROBE=$<TARGET_FILE:foxglove_probe>")
endforeach()

# shoal's MCAP files (tests/mcap/mcap_sample.cpp) read by @mcap/core, indexed and streamed.
add_test(NAME node:read_mcap_sample COMMAND ${SHOAL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/read_mcap_sample.mjs
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(node:read_mcap_sample PROPERTIES LABELS node TIMEOUT 120
                     FIXTURES_REQUIRED node_modules
                     ENVIRONMENT "SHOAL_MCAP_SAMPLE=$<TARGET_FILE:mcap_sample>")
