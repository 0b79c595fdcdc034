# shoal-view's server side. The Foxglove WebSocket protocol, the server's
# state (channels, clients, their bounded queues), the callers' inbox, the
# HTTP routes and the --listen parser are pure (no sockets):
# shoal_view_protocol, unit-tested on their own.
add_library(shoal_view_protocol STATIC foxglove_protocol.cpp outgoing_queue.cpp server_state.cpp
                                       command_inbox.cpp http_route.cpp listen_address.cpp)
target_include_directories(shoal_view_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shoal_view_protocol PUBLIC nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
shoal_target_defaults(shoal_view_protocol)
