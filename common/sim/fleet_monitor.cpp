// SPDX-License-Identifier: Apache-2.0
#include "sim/fleet_monitor.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "control/leadership.hpp"

namespace shoal {

const char* DroneStateName(DroneState s) noexcept {
  switch (s) {
    case DroneState::kStarting:
      return "STARTING";
    case DroneState::kReady:
      return "READY";
    case DroneState::kRunning:
      return "RUNNING";
    case DroneState::kStale:
      return "STALE";
    case DroneState::kFailsafe:
      return "FAILSAFE";
    case DroneState::kDone:
      return "DONE";
    case DroneState::kDisarmed:
      return "DISARMED";
  }
  return "?";
}

FleetMonitor::FleetMonitor(const Scenario& scenario, std::uint64_t run_id, EventSink event)
    : scenario_(scenario), run_id_(run_id), event_(std::move(event)) {
  for (std::size_t k = 0; k < scenario_.vehicles.size(); ++k)
    if (scenario_.vehicles[k].leader) leader_index_ = static_cast<int>(k);
  leading_ = scenario_.LeaderId();
}

FleetMonitor::Outcome FleetMonitor::OnStatus(const DroneStatusReport& s, double t_s) {
  Outcome o;
  if (s.run_id != run_id_ && s.state != DroneState::kStarting) {
    busy_.insert(s.drone_id);  // alive, but in another run
    return o;
  }
  OnProcess(s);
  const auto it = state_.find(s.drone_id);
  const DroneState prev = it != state_.end() ? it->second : DroneState::kStarting;
  state_[s.drone_id] = s.state;
  // A restarted drone may go from RUNNING to RUNNING ("joined the run in
  // progress") with its intermediate states replaced in its writer's
  // history before this reader matched it: the detail tells.
  std::string& prev_detail = detail_[s.drone_id];
  const bool detail_changed = prev_detail != s.detail;
  prev_detail = s.detail;
  if (s.state != prev || detail_changed)
    event_(fmt::format("drone {}: {} ({})", s.drone_id, DroneStateName(s.state), s.detail));
  o.new_failsafe = s.state == DroneState::kFailsafe && failsafe_.insert(s.drone_id).second;
  // DONE before the STOP (a signal to the drone alone): gone from the run.
  if (s.state == DroneState::kDone && prev != DroneState::kDone && started_ && !stopping_) {
    event_(fmt::format("drone {} left the run before its end ({})", s.drone_id, s.detail));
    Lose(s.drone_id);
  }
  o.arm = MaybeArm(s, t_s);
  return o;
}

void FleetMonitor::OnProcess(const DroneStatusReport& s) {
  // A new process for a drone (restarted): back in the formation once armed.
  const auto inc = incarnation_.find(s.drone_id);
  if (inc != incarnation_.end() && inc->second != s.incarnation && s.incarnation != 0) {
    // The old process is gone: lost, whether or not its loss of liveliness
    // was seen (keep-last 1: the new process's first status may replace it
    // in the reader).
    event_(fmt::format("drone {}: a new process (restarted)", s.drone_id));
    Lose(s.drone_id);
    lost_.erase(std::find(lost_.begin(), lost_.end(), s.drone_id));
    ++rejoins_;
  }
  incarnation_[s.drone_id] = s.incarnation;
  // The same process speaking again after its liveliness was lost (it
  // stalled: SIGSTOP, an overloaded machine): back in the formation.
  if (auto it = std::find(lost_.begin(), lost_.end(), s.drone_id);
      it != lost_.end() && s.run_id == run_id_) {
    lost_.erase(it);
    ++returns_;
    event_(fmt::format("drone {} is back (the same process, after a stall)", s.drone_id));
  }
}

std::optional<ArmOrder> FleetMonitor::MaybeArm(const DroneStatusReport& s, double t_s) {
  if (s.state != DroneState::kDisarmed || !s.ready_to_arm || s.run_id != run_id_) return {};
  if (!scenario_.faults.rearm) return {};
  std::uint64_t& armed = armed_incarnation_[s.drone_id];
  if (armed == s.incarnation) return {};
  armed = s.incarnation;
  return ArmOrder{s.drone_id, run_id_, s.incarnation, t_s, true, "fresh data after rejoining"};
}

void FleetMonitor::OnGone(int id) {
  const auto it = state_.find(id);
  if (it != state_.end() && it->second == DroneState::kDone) return;  // it finished
  event_(fmt::format("drone {} lost liveliness (process gone?)", id));
  if (it != state_.end() && !busy_.count(id)) Lose(id);
}

void FleetMonitor::Lose(int id) {
  if (IsLost(id)) return;
  lost_.insert(std::upper_bound(lost_.begin(), lost_.end(), id), id);
  degraded_ = true;
  const int next = ActiveLeader(scenario_.LeaderId(), scenario_.faults.leader_successors, lost_);
  if (id == leading_) {
    event_(next != 0
               ? fmt::format("the leader (drone {}) is lost: drone {} is its successor", id, next)
               : fmt::format("the leader (drone {}) is lost and no successor is left", id));
  }
  const std::vector<int> cut = CutOffFromReference(scenario_, lost_);
  if (!cut.empty()) {
    event_(fmt::format("drone(s) {} can no longer reach the reference (lost: {})",
                       fmt::join(cut, ", "), fmt::join(lost_, ", ")));
  } else {
    event_(fmt::format("the sensing graph still reaches every live drone (lost: {})",
                       fmt::join(lost_, ", ")));
  }
}

void FleetMonitor::OnRow(std::size_t index, int id, bool successor_leads) {
  if (successor_leads && leading_ != id) {
    event_(fmt::format("hand-over: drone {} leads in place of drone {}", id, leading_));
    leading_ = id;
    ++handovers_;
    degraded_ = true;
  } else if (!successor_leads && leading_ == id && static_cast<int>(index) != leader_index_) {
    leading_ = scenario_.LeaderId();
    event_(fmt::format("hand-over: drone {} leads again in place of drone {}", leading_, id));
    ++handovers_;
  }
}

bool FleetMonitor::IsLost(int id) const {
  return std::binary_search(lost_.begin(), lost_.end(), id);
}

std::optional<DroneState> FleetMonitor::StateOf(int id) const {
  const auto it = state_.find(id);
  if (it == state_.end()) return std::nullopt;
  return it->second;
}

bool FleetMonitor::AllIn(DroneState state) const {
  return std::all_of(scenario_.vehicles.begin(), scenario_.vehicles.end(),
                     [&](const VehicleSpec& v) { return StateOf(v.id) == state; });
}

int FleetMonitor::FirstIn(DroneState state) const {
  for (const auto& [id, st] : state_)
    if (st == state) return id;
  return 0;
}

}  // namespace shoal
