# shoal_record: observing a run from outside (RunObserver over a RawTap) and
# recording it (McapSink: run.mcap). Depends on DDS, the view model and the
# MCAP writer.
add_library(shoal_record STATIC run_observer.cpp mcap_sink.cpp)
target_include_directories(shoal_record PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_record PUBLIC shoal_dds shoal_view shoal_mcap shoal_idl_texts spdlog::spdlog)
shoal_target_defaults(shoal_record)
