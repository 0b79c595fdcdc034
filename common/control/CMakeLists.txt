# SPDX-License-Identifier: Apache-2.0
add_library(shoal_control STATIC
  params.cpp
  care.cpp
  consensus.cpp
  neural_network.cpp
  collision_avoidance.cpp
  formation.cpp
  leadership.cpp
  shapes.cpp
  reference_path.cpp
  obstacle_detour.cpp
  dannc_controller.cpp
  own_state_predictor.cpp
  onboard_controller.cpp)
target_include_directories(shoal_control PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_control PUBLIC shoal_model Eigen3::Eigen)
shoal_target_defaults(shoal_control)
