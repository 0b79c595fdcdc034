# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(sim_test
                SOURCES harness_test.cpp formation_record_test.cpp world_test.cpp metrics_test.cpp
                        verdict_test.cpp step_join_test.cpp command_watchdog_test.cpp
                        fleet_monitor_test.cpp loop_timing_test.cpp
                LIBS shoal_sim)
target_compile_definitions(sim_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
