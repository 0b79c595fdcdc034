add_subdirectory(drone)
add_subdirectory(supervisor)
