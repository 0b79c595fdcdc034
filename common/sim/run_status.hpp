// SPDX-License-Identifier: Apache-2.0
#pragma once
// The control plane of a run as domain types: the life cycle of a drone and of
// the plant, the supervisor's run commands, its arm decisions and the
// recorder's progress. The wire types (idl/*.idl) convert to and from these
// at the edge of a process (dds/status_adapters.hpp); the policies that act
// on them (sim/fleet_monitor.hpp) never see IDL. The enumerators keep the
// order, and so the values, of the IDL enums.

#include <cstdint>
#include <string>

#include "scenario/scenario.hpp"

namespace shoal {

/// A drone's life cycle (idl/drone_status.idl).
enum class DroneState {
  kStarting,  ///< process up, not configured
  kReady,     ///< configured, waiting for START
  kRunning,   ///< controlling
  kStale,     ///< own-state data older than the stale limit: zero thrust until fresh
  kFailsafe,  ///< zero thrust after a fault
  kDone,      ///< run finished
  kDisarmed,  ///< joined a run in progress: zero thrust until the supervisor arms it
};

/// "STARTING", "READY", ... as the events name them.
const char* DroneStateName(DroneState s) noexcept;

/// DroneStatus: what a drone says of itself, on every change of state.
struct DroneStatusReport {
  int drone_id = 0;
  std::uint64_t run_id = 0;  ///< 0 before CONFIGURE
  std::uint64_t step = 0;    ///< last control step executed
  double t_s = 0.0;          ///< run time of the change (s)
  DroneState state = DroneState::kStarting;
  std::string detail;             ///< why, e.g. the fault (at most 64 characters on the wire)
  std::uint64_t incarnation = 0;  ///< random per process start, never 0
  bool ready_to_arm = false;      ///< disarmed with fresh data: waiting for the arm
};

/// The plant's life cycle (idl/plant_status.idl).
enum class PlantState {
  kReady,        ///< scenario loaded, waiting for START
  kRunning,      ///< integrating
  kDone,         ///< run finished normally
  kError,        ///< run aborted: see the detail
  kIdle,         ///< up, waiting for a run (run id 0)
  kConfiguring,  ///< loading the scenario, waiting for every drone to match
  kInterrupted,  ///< ended by a signal to the plant
};

/// PlantStatus: the plant's state and its loop's figures (about once a second
/// while running; every other status covers the whole run).
struct PlantStatusReport {
  std::uint64_t run_id = 0;
  std::uint64_t step = 0;  ///< current control step
  double t_s = 0.0;        ///< current run time (s)
  PlantState state = PlantState::kIdle;
  long misses = 0;  ///< commands not received in time so far (all drones)
  std::string detail;
  long lost_drones = 0;              ///< lost now
  long drones_ever_lost = 0;         ///< lost at least once in this run
  std::int64_t latency_samples = 0;  ///< commands timed so far (0 in lockstep)
  double latency_p50_us = 0.0, latency_p99_us = 0.0, latency_max_us = 0.0;
  long late_commands = 0;  ///< realtime: commands that missed their step's window
  double start_lateness_p99_us = 0.0, start_lateness_max_us = 0.0;
  long rejected_samples = 0;
  ClockMode clock = ClockMode::kLockstep;
  double rate_factor = 1.0;  ///< realtime: simulated seconds per wall-clock second
};

/// RunControl commands (idl/run_control.idl).
enum class RunCommand { kConfigure, kStart, kStop };

/// RunControl: the supervisor's command to every process of a run.
struct RunOrder {
  std::uint64_t run_id = 0;  ///< never 0
  RunCommand command = RunCommand::kConfigure;
  std::uint64_t step = 0;  ///< STOP: the step it applies at; else 0
  double t_s = 0.0;        ///< run time of the command (0 before START)
  std::string scenario_path;
  ClockMode clock = ClockMode::kLockstep;
  double rate_factor = 1.0;
};

/// ArmCommand: the supervisor's decision for one drone process.
struct ArmOrder {
  int drone_id = 0;
  std::uint64_t run_id = 0;
  std::uint64_t incarnation = 0;  ///< the process it answers
  double t_s = 0.0;               ///< run time of the decision (s)
  bool armed = false;
  std::string reason;
};

/// RecorderStatus: steps 0 .. recorded_steps-1 are written (or counted as gaps).
struct RecorderProgress {
  std::uint64_t run_id = 0;
  std::uint64_t recorded_steps = 0;
};

}  // namespace shoal
