# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(control_test
  SOURCES
    params_test.cpp
    care_test.cpp
    projection_test.cpp
    neural_network_test.cpp
    consensus_test.cpp
    robust_term_test.cpp
    collision_avoidance_test.cpp
    formation_test.cpp
    shapes_test.cpp
    reference_path_test.cpp
    obstacle_detour_test.cpp
    obstacle_repulsion_test.cpp
    heave_test.cpp
    dannc_controller_test.cpp
    onboard_controller_test.cpp
    own_state_predictor_test.cpp
  LIBS shoal_control)
