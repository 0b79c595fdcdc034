add_subdirectory(drone)
add_subdirectory(supervisor)
add_subdirectory(view)
