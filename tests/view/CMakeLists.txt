# agents/view: the pure units of shoal-view's server (Catch2).
shoal_unit_test(view_protocol_test
                SOURCES foxglove_protocol_test.cpp outgoing_queue_test.cpp server_state_test.cpp
                        command_inbox_test.cpp http_route_test.cpp listen_address_test.cpp
                LIBS shoal_view_protocol)
