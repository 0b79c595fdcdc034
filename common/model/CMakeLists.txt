# SPDX-License-Identifier: Apache-2.0
add_library(shoal_model STATIC vehicle_model.cpp bluerov2.cpp)
target_include_directories(shoal_model PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_model PUBLIC Eigen3::Eigen)
shoal_target_defaults(shoal_model)
