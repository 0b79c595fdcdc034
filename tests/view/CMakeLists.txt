shoal_unit_test(view_model_test SOURCES view_model_test.cpp LIBS shoal_view)
target_compile_definitions(view_model_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
