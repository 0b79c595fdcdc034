# SPDX-License-Identifier: Apache-2.0
# shoal-sim: the paper's closed loop in one process (plant world and every
# drone's on-board controller), for quick runs and as the reference the
# distributed lockstep run must reproduce.
add_executable(shoal-sim shoal_sim_main.cpp)
target_link_libraries(shoal-sim PRIVATE shoal_sim shoal_run_mcap shoal_cli spdlog::spdlog)
shoal_target_defaults(shoal-sim)

# shoal-plant: the world behind DDS.
add_executable(shoal-plant plant_main.cpp plant_node.cpp plant_step.cpp)
target_link_libraries(shoal-plant PRIVATE shoal_sim shoal_dds shoal_app)
shoal_target_defaults(shoal-plant)
