# Node tests: shoal's outputs read by clients and decoders that are not
# shoal's (package.json, exact versions in package-lock.json). The fixture
# installs them into tests/node/node_modules (gitignored) with npm ci.
add_test(NAME node_modules_install COMMAND npm ci --no-audit --no-fund
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(node_modules_install PROPERTIES FIXTURES_SETUP node_modules LABELS node
                     TIMEOUT 600)

# The Foxglove WebSocket server (agents/view/foxglove_server) through its
# probe (tests/view/foxglove_probe.cpp): node:ws_client, node:ws_malformed,
# node:ws_port_in_use, node:ws_http.
foreach(test ws_client ws_malformed ws_port_in_use ws_http)
  add_test(NAME node:${test} COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/${test}.mjs)
  set_tests_properties(node:${test} PROPERTIES
    LABELS node
    FIXTURES_REQUIRED node_modules
    TIMEOUT 180
    ENVIRONMENT "SHOAL_FOXGLOVE_PROBE=$<TARGET_FILE:foxglove_probe>")
endforeach()
