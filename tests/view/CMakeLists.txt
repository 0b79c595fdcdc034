shoal_unit_test(view_model_test SOURCES view_model_test.cpp LIBS shoal_view)
target_compile_definitions(view_model_test PRIVATE SHOAL_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

# The built-in page of shoal-view embedded as the files of agents/view/web.
shoal_unit_test(view_page_test SOURCES page_files_test.cpp LIBS shoal_view_page)
target_compile_definitions(view_page_test
                           PRIVATE SHOAL_VIEW_WEB_DIR="${PROJECT_SOURCE_DIR}/agents/view/web")
