# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(model_test
  SOURCES
    types_test.cpp
    rk4_test.cpp
    vehicle_model_test.cpp
    bluerov2_test.cpp
  LIBS shoal_model)
