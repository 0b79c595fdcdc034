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
