// SPDX-License-Identifier: Apache-2.0
#pragma once
// The supervisor's picture of its fleet: which drones are in which state,
// which are lost, which came back, who leads, and when a drone that rejoined
// is armed. Pulled out of the supervisor so the policy reads in one place
// and is tested branch by branch; the supervisor feeds it what it received
// (statuses already checked for their sender and id, telemetry rows) and
// sends the arm orders it returns. Events (one line each, for events.log)
// go to the sink given at construction.
//
// The rules (docs/faults.md):
// - A drone is lost when its status writer loses liveliness (its process is
//   gone or stalls past the lease), when a new process speaks for it (a
//   restart: the old one is gone, whether or not its loss was seen), or when
//   it reports DONE before the run's STOP (it left). A loss that cuts drones
//   off from the reference says who; the leader's loss names its successor
//   (control/leadership.hpp).
// - A lost drone is back when the same process speaks again in this run (a
//   stall: a "return"); a new process for it counts a "rejoin" and flies
//   again once armed.
// - Arming (faults.rearm): a rejoined drone that reports DISARMED with fresh
//   data gets one ArmOrder per process (incarnation).
// - Hand-over: the telemetry rows tell who leads (the successor bit). The
//   first row of a successor that leads is a hand-over and makes the run
//   degraded; the first row of the scenario's leader without it is the
//   hand-back.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "sim/run_status.hpp"

namespace shoal {

class FleetMonitor {
 public:
  using EventSink = std::function<void(const std::string&)>;

  FleetMonitor(const Scenario& scenario, std::uint64_t run_id, EventSink event);

  /// The run to watch (an attaching supervisor learns it from the plant).
  void SetRunId(std::uint64_t run_id) { run_id_ = run_id; }
  /// START was sent: from now on a drone that says DONE has left the run.
  void Started() { started_ = true; }
  /// STOP was sent: DONE is the run's end.
  void Stopping() { stopping_ = true; }

  struct Outcome {
    std::optional<ArmOrder> arm;  ///< to send to the drone
    bool new_failsafe = false;    ///< the drone entered FAILSAFE for the first time in this run
  };
  /// A status of a drone of the scenario, written by that drone. `t_s`: the
  /// run time now (stamps the arm order).
  Outcome OnStatus(const DroneStatusReport& s, double t_s);
  /// The drone's status instance lost its last writer (liveliness lost).
  void OnGone(int id);
  /// A recorded telemetry row of the drone at scenario index `index`.
  void OnRow(std::size_t index, int id, bool successor_leads);
  /// Counts the drone as lost (idempotent) and says what follows from it.
  void Lose(int id);
  /// The plant lost drones this supervisor did not see go: the run is degraded.
  void MarkDegraded() { degraded_ = true; }

  bool IsLost(int id) const;
  /// The drone's last state in this run, if it spoke in it.
  std::optional<DroneState> StateOf(int id) const;
  /// Whether the drone was seen busy with another run.
  bool Busy(int id) const { return busy_.count(id) != 0; }
  /// Whether every drone of the scenario is in `state`.
  bool AllIn(DroneState state) const;
  /// The first drone in `state`, 0 when none.
  int FirstIn(DroneState state) const;

  const std::vector<int>& lost() const { return lost_; }  ///< ascending
  long rejoins() const { return rejoins_; }
  long returns() const { return returns_; }
  long handovers() const { return handovers_; }
  int leading() const { return leading_; }
  bool degraded() const { return degraded_; }

 private:
  void OnProcess(const DroneStatusReport& s);
  std::optional<ArmOrder> MaybeArm(const DroneStatusReport& s, double t_s);

  const Scenario& scenario_;
  std::uint64_t run_id_;
  EventSink event_;
  int leader_index_ = 0;
  bool started_ = false, stopping_ = false;
  std::map<int, DroneState> state_;
  std::map<int, std::string> detail_;               ///< last status detail per drone
  std::set<int> busy_;                              ///< seen in another run
  std::set<int> failsafe_;                          ///< reported FAILSAFE once
  std::map<int, std::uint64_t> incarnation_;        ///< drone id -> its process
  std::map<int, std::uint64_t> armed_incarnation_;  ///< the process last armed
  std::vector<int> lost_;
  long rejoins_ = 0, returns_ = 0, handovers_ = 0;
  int leading_ = 0;
  bool degraded_ = false;
};

}  // namespace shoal
