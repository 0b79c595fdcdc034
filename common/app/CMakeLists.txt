# SPDX-License-Identifier: Apache-2.0
# shoal_app: what every shoal process shell shares (logging set-up, wall
# clock). Header-only; no control logic.
add_library(shoal_app INTERFACE)
target_include_directories(shoal_app INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_app INTERFACE spdlog::spdlog CLI11::CLI11 shoal_cli shoal_dds)
