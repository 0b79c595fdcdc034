# SPDX-License-Identifier: Apache-2.0
add_library(shoal_sim STATIC world.cpp metrics.cpp telemetry.cpp harness.cpp verdict.cpp step_join.cpp
                             fleet_monitor.cpp loop_timing.cpp)
target_include_directories(shoal_sim PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_sim PUBLIC shoal_scenario shoal_control shoal_model nlohmann_json::nlohmann_json fmt::fmt)
shoal_target_defaults(shoal_sim)
