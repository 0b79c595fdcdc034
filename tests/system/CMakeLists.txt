# SPDX-License-Identifier: Apache-2.0
# Multi-process tests: real shoal-plant, shoal-drone and shoal-supervisor
# processes over real Cyclone DDS (loopback), driven by python3 unittest.
# Each test gets a DDS domain of its own (100-149, then 200-229; Cyclone takes
# ids up to 232) so ctest -j runs them side by side without crosstalk; the
# launcher picks from 1-99 and the DDS unit tests use 150-199. Every claim is
# checked against the others (shoal_claim_domains, tests/CMakeLists.txt).

# Lists the endpoints of the shoal processes from DDS discovery alone.
add_executable(discovery_probe discovery_probe.cpp)
target_link_libraries(discovery_probe PRIVATE shoal_dds shoal_cli nlohmann_json::nlohmann_json)
shoal_target_defaults(discovery_probe)

# An intruder beside a run: what it can receive and inject (test_security).
add_executable(rogue rogue.cpp)
target_link_libraries(rogue PRIVATE shoal_dds shoal_cli nlohmann_json::nlohmann_json)
shoal_target_defaults(rogue)

# shoal_system_test(NAME <ctest name> DOMAIN <id> [DOMAINS <count>]
#                   TEST <module.Class.method> [TIMEOUT s] [SERIAL])
# The test uses domains DOMAIN..DOMAIN+count-1 (count 1 unless given: a sweep
# with --jobs 2 takes two).
function(shoal_system_test)
  cmake_parse_arguments(ARG "SERIAL" "NAME;DOMAIN;DOMAINS;TEST;TIMEOUT" "" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 180)
  endif()
  if(NOT ARG_DOMAINS)
    set(ARG_DOMAINS 1)
  endif()
  shoal_claim_domains(${ARG_DOMAIN} ${ARG_DOMAINS} system:${ARG_NAME})
  add_test(NAME system:${ARG_NAME}
           COMMAND ${SHOAL_PYTHON} -m unittest -v ${ARG_TEST}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(system:${ARG_NAME} PROPERTIES
    LABELS system
    TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "SHOAL_BIN_DIR=${CMAKE_BINARY_DIR}/bin;SHOAL_PROBE=$<TARGET_FILE:discovery_probe>;SHOAL_ROGUE=$<TARGET_FILE:rogue>;SHOAL_TEST_DOMAIN=${ARG_DOMAIN};SHOAL_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/runs/${ARG_NAME};SHOAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(ARG_SERIAL)
    # Wall-clock paced: keep the machine quiet around it.
    set_tests_properties(system:${ARG_NAME} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

shoal_system_test(NAME lockstep_matches_harness DOMAIN 101
                  TEST test_distributed.Lockstep.test_complete_mission_matches_the_harness)
shoal_system_test(NAME lockstep_determinism DOMAIN 102
                  TEST test_distributed.Lockstep.test_two_runs_with_one_seed_are_identical)
shoal_system_test(NAME realtime_complete_mission DOMAIN 103 TIMEOUT 300 SERIAL
                  TEST test_distributed.Realtime.test_complete_mission_at_rate_factor)
shoal_system_test(NAME drone_isolation DOMAIN 104
                  TEST test_distributed.Isolation.test_a_drone_receives_only_its_own_measurements)
shoal_system_test(NAME missing_drone DOMAIN 105
                  TEST test_faults.Faults.test_supervisor_fails_fast_when_a_drone_never_appears)
shoal_system_test(NAME interrupt DOMAIN 108
                  TEST test_faults.Faults.test_ctrl_c_keeps_what_was_recorded_and_leaves_no_process)
shoal_system_test(NAME bad_input DOMAIN 109
                  TEST test_faults.BadInput)
shoal_system_test(NAME two_runs_one_domain DOMAIN 110
                  TEST test_faults.Faults.test_two_runs_on_one_domain_do_not_mix)
# The sweep's workers use domains base and base + 1.
# A sweep with --jobs 2 runs on its domain and the next one (112-113, 114-115).
shoal_system_test(NAME sweep_small DOMAIN 112 DOMAINS 2 TIMEOUT 600
                  TEST test_sweep.Sweep.test_a_small_sweep_degrades_with_the_link_and_prediction_helps)
shoal_system_test(NAME sweep_resume DOMAIN 114 DOMAINS 2 TIMEOUT 600
                  TEST test_sweep.Sweep.test_an_interrupted_sweep_continues_where_it_stopped)
shoal_system_test(NAME sweep_retry DOMAIN 135 TIMEOUT 300
                  TEST test_sweep.Sweep.test_a_point_the_machine_fails_is_run_again_then_left_unrecorded)
shoal_system_test(NAME lossy_transport DOMAIN 116 TIMEOUT 300 SERIAL
                  TEST test_distributed.LossyTransport.test_ten_percent_packet_loss_is_measured_and_tolerated)
shoal_system_test(NAME respawn DOMAIN 117 TIMEOUT 300 SERIAL
                  TEST test_deploy.Respawn.test_a_killed_drone_is_started_again_and_rejoins)
shoal_system_test(NAME respawn_bounded DOMAIN 118 TIMEOUT 300 SERIAL
                  TEST test_deploy.Respawn.test_respawns_are_bounded)

# Containers: the image is a fixture the swarm tests need (built once, about
# 4 minutes from nothing; podman's layer cache makes a rebuild quick). The
# swarms run on container networks of their own; DOMAIN keeps them apart
# from everything else anyway.
shoal_system_test(NAME container_image DOMAIN 119 TIMEOUT 1800
                  TEST test_compose.ContainerImage.test_image_builds)
set_tests_properties(system:container_image PROPERTIES FIXTURES_SETUP container_image)
shoal_system_test(NAME compose_files DOMAIN 216
                  TEST test_compose.ComposeFiles)
shoal_system_test(NAME compose_swarm_3 DOMAIN 120 TIMEOUT 600
                  TEST test_compose.ComposeSwarm.test_three_drone_swarm_flies_like_the_local_run)
shoal_system_test(NAME compose_swarm_10 DOMAIN 121 TIMEOUT 600
                  TEST test_compose.ComposeSwarm.test_ten_drone_swarm_from_a_generated_file)
shoal_system_test(NAME compose_restart DOMAIN 122 TIMEOUT 600 SERIAL
                  TEST test_compose.ComposeSwarm.test_a_crashed_drone_container_restarts_and_rejoins)
shoal_system_test(NAME compose_swarm_secure DOMAIN 141 TIMEOUT 600
                  TEST test_compose.ComposeSwarm.test_a_secure_swarm_flies_like_the_plain_one)
# A viewer container, watched from the host by a Foxglove client (tests/node).
shoal_system_test(NAME compose_view DOMAIN 218 TIMEOUT 600 SERIAL
                  TEST test_compose.ComposeSwarm.test_a_swarm_with_a_viewer_is_watched_from_the_host)
set_tests_properties(system:compose_swarm_3 system:compose_swarm_10 system:compose_restart
                     system:compose_swarm_secure
                     PROPERTIES FIXTURES_REQUIRED container_image)
set_tests_properties(system:compose_view PROPERTIES FIXTURES_REQUIRED "container_image;node_modules")

# Emulated hosts (network namespaces, root): a tag of their own per test.
shoal_system_test(NAME netns_multicast DOMAIN 123
                  TEST test_netns.EmulatedHosts.test_lockstep_across_hosts_with_multicast_discovery)
shoal_system_test(NAME netns_unicast DOMAIN 124
                  TEST test_netns.EmulatedHosts.test_lockstep_across_hosts_with_unicast_discovery)
shoal_system_test(NAME netns_secure DOMAIN 142 TIMEOUT 300
                  TEST test_netns.EmulatedHosts.test_secure_lockstep_across_hosts_with_unicast_discovery)
shoal_system_test(NAME netns_realtime DOMAIN 125 TIMEOUT 300 SERIAL
                  TEST test_netns.EmulatedHosts.test_realtime_mission_across_hosts)
shoal_system_test(NAME netns_link_loss DOMAIN 126 TIMEOUT 300 SERIAL
                  TEST test_netns.EmulatedHosts.test_link_loss_on_the_bridge)
shoal_system_test(NAME netns_interrupt DOMAIN 127
                  TEST test_netns.EmulatedHosts.test_interrupted_run_leaves_no_namespace)
shoal_system_test(NAME netns_bad_requests DOMAIN 128
                  TEST test_netns.EmulatedHosts.test_bad_requests_are_refused)
shoal_system_test(NAME systemd_unit DOMAIN 129
                  TEST test_deploy.SystemdUnit.test_unit_verifies_and_runs_the_drone)
shoal_system_test(NAME stalled_drone DOMAIN 130 SERIAL
                  TEST test_faults.Faults.test_a_stalled_drone_gets_zero_thrust_then_flies_on)
shoal_system_test(NAME plant_interrupted DOMAIN 131
                  TEST test_faults.Faults.test_a_signal_to_the_plant_is_an_interruption)
shoal_system_test(NAME swarm_30 DOMAIN 132 TIMEOUT 300
                  TEST test_deploy.LargeSwarm.test_thirty_drones_in_lockstep_match_the_harness)
# The benchmark command (domain and domain - 1 for ddsperf).
shoal_system_test(NAME bench_smoke DOMAIN 134 TIMEOUT 600 SERIAL
                  TEST test_bench.Bench.test_a_small_bench_prints_every_row)
# DDS Security (test_security.py): a secure run, intruders, bad credentials.
shoal_system_test(NAME secure_run DOMAIN 136 TIMEOUT 300
                  TEST test_security.Secure.test_a_secure_run_flies_as_the_plain_one_and_intruders_get_nothing)
shoal_system_test(NAME secure_run_stolen_key DOMAIN 143 TIMEOUT 300
                  TEST test_security.Secure.test_a_drone_cannot_speak_for_another_even_with_its_own_key)
shoal_system_test(NAME insecure_run_intruder DOMAIN 137
                  TEST test_security.Secure.test_without_security_an_intruder_reads_and_injects)
shoal_system_test(NAME secure_launch DOMAIN 138 TIMEOUT 300
                  TEST test_security.Secure.test_the_launcher_makes_a_keystore_for_the_scenario)
shoal_system_test(NAME bad_credentials DOMAIN 139
                  TEST test_security.BadCredentials.test_bad_credentials_stop_the_process_with_the_file_named)
shoal_system_test(NAME keystore_bad_requests DOMAIN 140
                  TEST test_security.BadCredentials.test_the_keystore_tool_refuses_bad_requests)

# Faults and failsafes (docs/faults.md, "Faults and failsafes"): one test per fault.
shoal_system_test(NAME fault_killed_follower DOMAIN 106
                  TEST test_failsafes.Failsafes.test_a_killed_follower_is_lost_within_the_lease)
shoal_system_test(NAME fault_killed_leader DOMAIN 107
                  TEST test_failsafes.Failsafes.test_the_leader_killed_hands_over_to_its_successor)
shoal_system_test(NAME fault_leader_no_successor DOMAIN 144
                  TEST test_failsafes.Failsafes.test_the_leader_killed_without_a_successor_says_who_is_cut_off)
shoal_system_test(NAME fault_killed_plant DOMAIN 145
                  TEST test_failsafes.Failsafes.test_a_killed_plant_puts_the_drones_in_failsafe_within_the_lease)
shoal_system_test(NAME fault_killed_supervisor DOMAIN 146 SERIAL
                  TEST test_failsafes.Failsafes.test_a_killed_supervisor_the_mission_goes_on_and_a_new_one_attaches)
shoal_system_test(NAME fault_supervisor_hold DOMAIN 147 SERIAL
                  TEST test_failsafes.Failsafes.test_hold_policy_the_leader_holds_until_a_supervisor_is_back)
shoal_system_test(NAME bad_samples DOMAIN 133 TIMEOUT 180 SERIAL
                  TEST test_bad_samples.BadSamples.test_malformed_samples_are_rejected_counted_and_the_run_flies_on)
shoal_system_test(NAME forged_instance_end DOMAIN 149 SERIAL
                  TEST test_bad_samples.ForgedEnd)
shoal_system_test(NAME fault_stalled_plant DOMAIN 148 SERIAL
                  TEST test_failsafes.Failsafes.test_a_stalled_plant_makes_the_drones_stale_then_they_resume)
# The shipped scenarios beyond the paper (test_beyond.py), launcher vs harness.
shoal_system_test(NAME wedge_10_field DOMAIN 111 TIMEOUT 600
                  TEST test_beyond.Beyond.test_wedge_through_an_obstacle_field_and_a_passage)
shoal_system_test(NAME grid_30_column DOMAIN 200 TIMEOUT 900
                  TEST test_beyond.Beyond.test_grid_changes_into_a_column_through_a_gap)
shoal_system_test(NAME bluerov2_depth DOMAIN 201 TIMEOUT 300
                  TEST test_beyond.Beyond.test_six_dof_formation_changes_depth_while_tracking)
# The recorder in a lockstep run (test_recorder.py): held within reach, or gone.
shoal_system_test(NAME stalled_recorder DOMAIN 202 SERIAL
                  TEST test_recorder.Recorder.test_a_stalled_recorder_holds_the_plant_and_loses_nothing)
shoal_system_test(NAME recorder_gone DOMAIN 203 SERIAL
                  TEST test_recorder.Recorder.test_a_recorder_gone_past_its_lease_holds_nothing_up_and_counts_its_gap)
shoal_system_test(NAME recorder_still DOMAIN 204 SERIAL
                  TEST test_recorder.Recorder.test_a_recorder_that_does_not_move_is_waited_for_only_so_long)
# Safety (test_safety.py): avoidance across the graph, d_in, the yaw loop.
shoal_system_test(NAME crossing_across_graph DOMAIN 205 TIMEOUT 300
                  TEST test_safety.Safety.test_crossing_drones_outside_the_graph_keep_clear_or_the_run_fails)
shoal_system_test(NAME sweep_own_state DOMAIN 214 DOMAINS 2 TIMEOUT 600
                  TEST test_sweep.Sweep.test_an_own_state_sweep_maps_the_boundary_with_and_without_compensation)
shoal_system_test(NAME own_state_delay DOMAIN 206 TIMEOUT 300
                  TEST test_safety.Safety.test_own_state_delay_unstable_yaw_is_caught_and_compensated)
# Watching and replaying (test_view.py): run.mcap in Foxglove's readers, a live
# shoal-view with a Foxglove client and Debian's chromium, replay, bad input.
shoal_system_test(NAME view_mcap DOMAIN 208 TIMEOUT 600
                  TEST test_view.McapRecording.test_run_mcap_read_by_foxglove_readers)
shoal_system_test(NAME view_no_mcap DOMAIN 209
                  TEST test_view.McapRecording.test_no_mcap)
shoal_system_test(NAME view_live_foxglove DOMAIN 210 TIMEOUT 300 SERIAL
                  TEST test_view.LiveView.test_foxglove_client_and_a_client_that_never_reads)
shoal_system_test(NAME view_live_page DOMAIN 211 TIMEOUT 300 SERIAL
                  TEST test_view.LiveView.test_page_draws_the_swarm_and_a_lost_drone)
shoal_system_test(NAME view_replay DOMAIN 212 TIMEOUT 300
                  TEST test_view.Replay.test_replay_to_a_foxglove_client)
shoal_system_test(NAME view_bad_input DOMAIN 213 TIMEOUT 300
                  TEST test_view.Replay.test_bad_replay_files_and_a_port_in_use)
shoal_system_test(NAME view_replay_page DOMAIN 219 TIMEOUT 300
                  TEST test_view.Replay.test_page_of_a_replay_pauses_and_plays)
# npm ci (tests/node) first; without node the fixture does not exist and
# these fail naming node.
set_tests_properties(system:view_mcap system:view_live_foxglove system:view_live_page
                     system:view_replay system:view_replay_page
                     PROPERTIES FIXTURES_REQUIRED node_modules)

# A domain's fixed ports against the kernel's ephemeral ones (deploy/dds-ports.py),
# in a network namespace of its own (root).
shoal_system_test(NAME dds_fixed_ports DOMAIN 217
                  TEST test_dds_ports.FixedPorts)

# --version, --help and exit status 2 of every executable and deploy tool
# (no DDS: the domain is claimed for the rule's sake).
shoal_system_test(NAME cli_conventions DOMAIN 220
                  TEST test_cli.CommandLine)
