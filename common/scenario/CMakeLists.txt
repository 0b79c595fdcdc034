# Scenario files (deploy/scenarios/*.yaml): loading and validation.
add_library(shoal_scenario STATIC scenario.cpp onboard_config.cpp)
target_include_directories(shoal_scenario PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_scenario PUBLIC shoal_channel shoal_control shoal_model PRIVATE yaml-cpp)
shoal_target_defaults(shoal_scenario)
