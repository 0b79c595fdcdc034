# SPDX-License-Identifier: Apache-2.0
# shoal_view: the view model (what a person watching a run sees) as JSON
# messages for the built-in page and for Foxglove. Pure: no DDS, no I/O.
add_library(shoal_view STATIC view_model.cpp foxglove_scene.cpp view_channels.cpp row_feed.cpp)
target_include_directories(shoal_view PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_view PUBLIC shoal_scenario shoal_sim shoal_control nlohmann_json::nlohmann_json)
shoal_target_defaults(shoal_view)
