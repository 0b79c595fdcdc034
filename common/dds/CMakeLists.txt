# shoal_dds: thin RAII C++ wrappers over the Cyclone DDS C API (participant,
# topic, typed reader/writer, waitset, QoS profiles, the topic table) and the
# IDL <-> domain adapters at the edge (adapters.hpp). Include as "dds/...".
find_package(Threads REQUIRED)

add_library(shoal_dds STATIC
  adapters.cpp
  error.cpp
  participant.cpp
  qos.cpp
  signal_watcher.cpp
  waitset.cpp
)
target_include_directories(shoal_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
# shoal_control: the domain types the adapters convert (control/measurement.hpp).
target_link_libraries(shoal_dds PUBLIC CycloneDDS::ddsc shoal_idl shoal_control Threads::Threads)
shoal_target_defaults(shoal_dds)
