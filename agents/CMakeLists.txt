# SPDX-License-Identifier: Apache-2.0
add_subdirectory(drone)
add_subdirectory(supervisor)
if(SHOAL_BUILD_VIEW)
  add_subdirectory(view)
endif()
