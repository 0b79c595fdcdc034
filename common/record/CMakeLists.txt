# SPDX-License-Identifier: Apache-2.0
# shoal_run_mcap: a run's record as run.mcap, without DDS (the view channels,
# attachments, metadata; channels of any schema). Used by the in-process
# harness (shoal-sim) and by shoal_record.
add_library(shoal_run_mcap STATIC run_mcap.cpp)
target_include_directories(shoal_run_mcap PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_run_mcap PUBLIC shoal_view shoal_mcap PRIVATE spdlog::spdlog)
shoal_target_defaults(shoal_run_mcap)

# shoal_record: observing a run from outside (RunObserver over a RawTap) and
# recording it (McapSink: run.mcap with every topic's CDR). Depends on DDS,
# the view model and shoal_run_mcap.
add_library(shoal_record STATIC run_observer.cpp mcap_sink.cpp)
target_include_directories(shoal_record PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_record PUBLIC shoal_dds shoal_view shoal_run_mcap shoal_idl_texts
                                          spdlog::spdlog)
shoal_target_defaults(shoal_record)
