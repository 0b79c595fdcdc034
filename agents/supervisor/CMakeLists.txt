# SPDX-License-Identifier: Apache-2.0
# shoal-supervisor: orchestrates and records a run (metrics and the CSV
# writer come from common/sim, shared with the in-process harness).
add_executable(shoal-supervisor supervisor_main.cpp supervisor_node.cpp supervisor_start.cpp
                                supervisor_summary.cpp run_recorder.cpp)
target_link_libraries(shoal-supervisor PRIVATE shoal_sim shoal_dds shoal_record shoal_app)
shoal_target_defaults(shoal-supervisor)
