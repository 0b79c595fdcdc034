# SPDX-License-Identifier: Apache-2.0
# shoal_dds: thin RAII C++ wrappers over the Cyclone DDS C API (participant,
# topic, typed reader/writer, waitset, QoS profiles, the topic table) and the
# IDL <-> domain adapters at the edge (adapters.hpp). Include as "dds/...".
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
# Debian ships Cyclone's DDS Security plugins in a private folder: find it so
# the participant can name the plugins by path.
find_library(SHOAL_DDS_SECURITY_AUTH dds_security_auth
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)

add_library(shoal_dds STATIC
  adapters.cpp
  record_adapters.cpp
  status_adapters.cpp
  error.cpp
  participant.cpp
  qos.cpp
  rejects.cpp
  security.cpp
  senders.cpp
  signal_watcher.cpp
  raw_tap.cpp
  cdr_peek.cpp
  waitset.cpp
)
target_include_directories(shoal_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
# shoal_control: the domain types the adapters convert (control/measurement.hpp).
target_link_libraries(shoal_dds PUBLIC CycloneDDS::ddsc shoal_idl shoal_control shoal_sim Threads::Threads
                                 PRIVATE OpenSSL::Crypto)
if(SHOAL_DDS_SECURITY_AUTH)
  get_filename_component(shoal_security_dir "${SHOAL_DDS_SECURITY_AUTH}" DIRECTORY)
  target_compile_definitions(shoal_dds PRIVATE SHOAL_DDS_SECURITY_DIR="${shoal_security_dir}")
else()
  message(WARNING "Cyclone's DDS Security plugins not found: --keystore will fail at start-up")
endif()
shoal_target_defaults(shoal_dds)
