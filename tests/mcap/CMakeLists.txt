# SPDX-License-Identifier: Apache-2.0
# The MCAP writer and reader, round trip and damaged files, and the replay's
# pacing; the steady-state allocations in an executable of its own (it
# replaces operator new).
shoal_unit_test(mcap_test SOURCES mcap_roundtrip_test.cpp mcap_damage_test.cpp player_test.cpp
                LIBS shoal_mcap)
shoal_unit_test(mcap_alloc_test SOURCES mcap_alloc_test.cpp LIBS shoal_mcap)
# The run's record without DDS (common/record/run_mcap.hpp), read back.
shoal_unit_test(run_mcap_test SOURCES run_mcap_test.cpp LIBS shoal_run_mcap)
target_compile_definitions(run_mcap_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

# Files of known content for the reader that is not ours (tests/node,
# node:read_mcap_sample).
add_executable(mcap_sample mcap_sample.cpp)
target_link_libraries(mcap_sample PRIVATE shoal_mcap nlohmann_json::nlohmann_json)
shoal_target_defaults(mcap_sample)
