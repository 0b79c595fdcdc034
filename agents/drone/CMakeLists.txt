# SPDX-License-Identifier: Apache-2.0
# shoal-drone: one drone's on-board computer. Depends on the control law, the
# scenario (its pre-dive configuration) and the DDS interface only: never on
# plant code (common/sim), so the same binary can run on a real vehicle.
add_executable(shoal-drone drone_main.cpp drone_node.cpp)
target_link_libraries(shoal-drone PRIVATE shoal_dds shoal_scenario shoal_control shoal_app)
shoal_target_defaults(shoal-drone)
