# SPDX-License-Identifier: Apache-2.0
# Benchmarks (google-benchmark): they print their figures and assert nothing,
# so they are not ctest tests. Run build/tests/bench/shoal_bench.
find_package(benchmark REQUIRED)
add_executable(shoal_bench loop_bench.cpp)
target_link_libraries(shoal_bench PRIVATE benchmark::benchmark shoal_sim shoal_scenario shoal_control)
target_compile_definitions(shoal_bench PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
shoal_target_defaults(shoal_bench)
