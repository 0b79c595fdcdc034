# SPDX-License-Identifier: Apache-2.0
# Heap allocations in the steady-state control step, counted by a replaced
# global operator new (an executable of its own).
shoal_unit_test(alloc_test SOURCES alloc_test.cpp LIBS shoal_sim shoal_dds shoal_control shoal_scenario)
target_compile_definitions(alloc_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
