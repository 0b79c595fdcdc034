shoal_unit_test(scenario_test SOURCES scenario_test.cpp schema_test.cpp LIBS shoal_scenario)
target_compile_definitions(scenario_test PRIVATE
  SHOAL_SCENARIO_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
