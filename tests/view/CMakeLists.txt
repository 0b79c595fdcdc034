# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(view_model_test SOURCES view_model_test.cpp row_feed_test.cpp LIBS shoal_view)
target_compile_definitions(view_model_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

# The built-in page of shoal-view embedded as the files of agents/view/web.
shoal_unit_test(view_page_test SOURCES page_files_test.cpp LIBS shoal_view_page)
target_compile_definitions(view_page_test
                           PRIVATE SHOAL_VIEW_WEB_DIR="${PROJECT_SOURCE_DIR}/agents/view/web")

# agents/view: the pure units of shoal-view's server (Catch2), and a probe
# process for the node tests of the server itself (tests/node/ws_*.mjs).
shoal_unit_test(view_protocol_test
                SOURCES foxglove_protocol_test.cpp outgoing_queue_test.cpp server_state_test.cpp
                        command_inbox_test.cpp http_route_test.cpp listen_address_test.cpp
                LIBS shoal_view_protocol)

# A FoxgloveServer with two channels (json and binary) and a latched one,
# publishing on command at a given rate; see foxglove_probe.cpp.
add_executable(foxglove_probe foxglove_probe.cpp)
target_link_libraries(foxglove_probe PRIVATE shoal_view_server shoal_cli spdlog::spdlog
                                             nlohmann_json::nlohmann_json fmt::fmt)
shoal_target_defaults(foxglove_probe)
