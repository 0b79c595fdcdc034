# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets, built only with -DSHOAL_FUZZ=ON and clang (deploy/fuzz.sh).
add_executable(scenario_fuzz scenario_fuzz.cpp)
target_link_libraries(scenario_fuzz PRIVATE shoal_scenario)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
shoal_target_defaults(scenario_fuzz)
