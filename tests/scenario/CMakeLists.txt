# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(scenario_test SOURCES scenario_test.cpp schema_test.cpp LIBS shoal_scenario)
target_compile_definitions(scenario_test PRIVATE
  SHOAL_SCENARIO_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

# docs/scenario-reference.md is printed from the schema's tables: regenerate
# it and fail, showing the difference, when the committed file is not that.
add_test(NAME docs:scenario_reference
         COMMAND bash -c "diff -u \"$0\" <(\"$1\" --schema-markdown) || {
                            echo \"$0 differs from the schema: regenerate it with\" \
                                 \"shoal-sim --schema-markdown > docs/scenario-reference.md\" >&2
                            exit 1; }"
                 ${PROJECT_SOURCE_DIR}/docs/scenario-reference.md $<TARGET_FILE:shoal-sim>)
set_tests_properties(docs:scenario_reference PROPERTIES LABELS "unit;docs")
