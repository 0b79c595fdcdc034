# SPDX-License-Identifier: Apache-2.0
# Scenario files (deploy/scenarios/*.yaml): loading and validation.
#   yaml_reader      typed reads out of the YAML tree, with lines and field paths
#   schema           the entry types, the walker and the Markdown reference
#   scenario_schema  the tables: every key of a scenario file, once (and _control, _world)
#   scenario         LoadScenario and the checks that involve several keys
#   scenario_queries what the processes ask of a loaded Scenario
add_library(shoal_scenario STATIC
  yaml_reader.cpp schema.cpp
  scenario_schema.cpp scenario_schema_control.cpp scenario_schema_world.cpp
  scenario.cpp scenario_queries.cpp onboard_config.cpp)
target_include_directories(shoal_scenario PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_scenario PUBLIC shoal_channel shoal_control shoal_model PRIVATE yaml-cpp)
shoal_target_defaults(shoal_scenario)
