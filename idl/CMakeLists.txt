# SPDX-License-Identifier: Apache-2.0
# DDS topic types of shoal: one .idl per topic, module `shoal`.
# `module shoal { struct Measurement }` generates the C struct
# `shoal_Measurement` and its descriptor `shoal_Measurement_desc` in
# ${CMAKE_CURRENT_BINARY_DIR}/measurement.h (include as "measurement.h").
set(SHOAL_IDL_FILES
  measurement.idl
  thrust_command.idl
  acoustic_out.idl
  ground_truth.idl
  drone_telemetry.idl
  drone_status.idl
  plant_status.idl
  run_control.idl
  arm_command.idl
  recorder_status.idl
)

# Every type states @final or @appendable; the warning catches one that does not.
idlc_generate(TARGET shoal_idl_gen FILES ${SHOAL_IDL_FILES} WARNINGS no-implicit-extensibility)

# idlc_generate makes an INTERFACE library whose sources compile into every
# target that links it. Link it PRIVATE into this one static library only, so
# the generated C is compiled once, and publish its include directory here.
add_library(shoal_idl STATIC shoal_idl.c)
target_link_libraries(shoal_idl PRIVATE shoal_idl_gen PUBLIC CycloneDDS::ddsc)
# Generated headers (binary dir) and the umbrella shoal_idl.h (source dir).
target_include_directories(shoal_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})

# The IDL text of every topic type, compiled in: recordings name their
# messages' schema with it (MCAP schema encoding "omgidl"). Regenerated when
# an .idl file changes.
set(shoal_idl_entries "")
list(LENGTH SHOAL_IDL_FILES SHOAL_IDL_COUNT)
foreach(idl ${SHOAL_IDL_FILES})
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${idl} text)
  string(FIND "${text}" ")shoal_idl\"" bad)
  if(NOT bad EQUAL -1)
    message(FATAL_ERROR "${idl} contains the raw-string delimiter )shoal_idl\"")
  endif()
  string(APPEND shoal_idl_entries "    {\"${idl}\", R\"shoal_idl(${text})shoal_idl\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl})
endforeach()
configure_file(idl_texts.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_texts.cpp @ONLY)
add_library(shoal_idl_texts STATIC ${CMAKE_CURRENT_BINARY_DIR}/idl_texts.cpp)
target_include_directories(shoal_idl_texts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
