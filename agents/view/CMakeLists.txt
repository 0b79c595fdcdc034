# SPDX-License-Identifier: Apache-2.0
# agents/view: shoal-view, the live viewer and replayer (Foxglove WebSocket
# protocol and a built-in page on one port).

# --- The built-in page: web/ embedded into shoal_view_page -----------------
#
# shoal_embed_files(<output.cpp> BASE <dir> FILES <relative paths...>
#                   HEADER <header> NAMESPACE <ns> FUNCTION <name>)
# generates <output.cpp> defining `<ns>::<name>()`, which returns every file
# as "/<path>" -> {content type, bytes} (see embed_files.cmake). It runs at
# build time and again whenever one of the files or the script changes.
function(shoal_embed_files output)
  cmake_parse_arguments(ARG "" "BASE;HEADER;NAMESPACE;FUNCTION" "FILES" ${ARGN})
  set(script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/embed_files.cmake)
  list(TRANSFORM ARG_FILES PREPEND ${ARG_BASE}/ OUTPUT_VARIABLE inputs)
  list(JOIN ARG_FILES "," files)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DBASE=${ARG_BASE} -DFILES=${files} -DOUTPUT=${output}
            -DHEADER=${ARG_HEADER} -DNAMESPACE=${ARG_NAMESPACE} -DFUNCTION=${ARG_FUNCTION}
            -P ${script}
    DEPENDS ${inputs} ${script}
    COMMENT "Embedding ${files} into ${output}"
    VERBATIM)
endfunction()

# Every file of web/ (tests/view/page_files_test.cpp fails when one is missing here).
set(SHOAL_VIEW_PAGE_FILES index.html view.js view.css)
shoal_embed_files(${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp
                  BASE ${CMAKE_CURRENT_SOURCE_DIR}/web
                  FILES ${SHOAL_VIEW_PAGE_FILES}
                  HEADER page_files.hpp
                  NAMESPACE shoal::view
                  FUNCTION PageFiles)
add_library(shoal_view_page STATIC ${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp)
target_include_directories(shoal_view_page PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
shoal_target_defaults(shoal_view_page)
# --- end of the built-in page -------------------------------------------------

# shoal-view's server side. The Foxglove WebSocket protocol, the server's
# state (channels, clients, their bounded queues), the callers' inbox, the
# HTTP routes and the --listen parser are pure (no sockets):
# shoal_view_protocol, unit-tested on their own. shoal_view_server
# puts them on one port; foxglove_server.cpp is the only translation unit
# that includes Boost.Beast (header-only, Debian's Boost 1.74; it compiles
# slowly).
add_library(shoal_view_protocol STATIC foxglove_protocol.cpp outgoing_queue.cpp server_state.cpp
                                       command_inbox.cpp http_route.cpp listen_address.cpp)
target_include_directories(shoal_view_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shoal_view_protocol PUBLIC nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
shoal_target_defaults(shoal_view_protocol)

find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(shoal_view_server STATIC foxglove_server.cpp)
target_link_libraries(shoal_view_server PUBLIC shoal_view_protocol Threads::Threads
                                        PRIVATE Boost::headers fmt::fmt spdlog::spdlog)
# beast::string_view is std::string_view.
target_compile_definitions(shoal_view_server PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
shoal_target_defaults(shoal_view_server)

# shoal-view itself: the live observer (common/record's RunObserver into
# FoxgloveSink) or a run.mcap's replay, on the server above.
add_executable(shoal-view view_main.cpp view_node.cpp foxglove_sink.cpp replay.cpp)
target_link_libraries(shoal-view PRIVATE shoal_view_server shoal_view_page shoal_record shoal_mcap
                                         shoal_app CLI11::CLI11 spdlog::spdlog)
shoal_target_defaults(shoal-view)
