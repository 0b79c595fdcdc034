find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 executable per library, mirroring common/<lib>.
function(shoal_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain ${ARG_LIBS})
  shoal_target_defaults(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES LABELS unit)
endfunction()

add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(dds)
add_subdirectory(system)
