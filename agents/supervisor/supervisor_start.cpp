// SPDX-License-Identifier: Apache-2.0
// Getting a run going: CONFIGURE until the plant and every drone are ready
// (or name who is not), or --attach to a run in progress.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <filesystem>

#include "supervisor_node.hpp"

namespace shoal::app {

bool SupervisorNode::WaitAttach() {
  Event(fmt::format("attach: looking for a run of {} in progress", opt_.scenario_path));
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opt_.ready_timeout_s);
  std::array<dds_attach_t, 8> fired{};
  dds::SampleBuffer<shoal_PlantStatus, 8> ps;
  PlantStatusReport r;
  while (!stop_) {
    for (std::int32_t n; (n = pstatus_.TakeInto(ps)) > 0;) {
      for (std::int32_t i = 0; i < n; ++i) {
        if (!ps.info(i).valid_data || dds::FromIdl(ps[i], r) != dds::ConvertStatus::kOk ||
            r.state != PlantState::kRunning)
          continue;
        run_id_ = r.run_id;
        attached_at_step_ = r.step;
        plant_.status = r;
        // The run's clock, as the plant runs it (not this command line's).
        scenario_.clock = r.clock;
        if (r.clock == ClockMode::kRealtime && r.rate_factor > 0.0)
          opt_.rate_factor = r.rate_factor;
      }
    }
    if (plant_.status) {
      fleet_.SetRunId(run_id_);
      Event(fmt::format("attach: run {:#x} at step {}", run_id_, attached_at_step_));
      WriteRunControl(RunCommand::kStart);  // late joiners find the run again
      return true;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      not_ready_ =
          fmt::format("attach: no run in progress found within {} s", opt_.ready_timeout_s);
      Event(not_ready_);
      return false;
    }
    waitset_.Wait(std::chrono::milliseconds(100), fired);
  }
  return false;
}

bool SupervisorNode::WaitReady() {
  WriteRunControl(RunCommand::kConfigure);
  const bool realtime = scenario_.clock == ClockMode::kRealtime;
  Event(fmt::format("run {:#x}: configure {} ({} drones, {} clock{})", run_id_,
                    std::filesystem::absolute(opt_.scenario_path).string(),
                    scenario_.vehicles.size(), realtime ? "realtime" : "lockstep",
                    realtime ? fmt::format(" x{}", opt_.rate_factor) : ""));
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opt_.ready_timeout_s);
  std::array<dds_attach_t, 8> fired{};
  while (!stop_) {
    TakeStatus();
    if (plant_.error) {
      not_ready_ = "plant failed to configure: " + plant_.detail;
      Event(not_ready_);
      return false;
    }
    if (const int id = fleet_.FirstIn(DroneState::kFailsafe)) {
      not_ready_ = fmt::format("drone {} failed to configure", id);
      Event(not_ready_);
      return false;
    }
    const std::string missing = NotReadyYet();
    if (missing.empty()) return true;
    if (std::chrono::steady_clock::now() > deadline) {
      not_ready_ = fmt::format("not ready after {} s: {}", opt_.ready_timeout_s, missing);
      Event(not_ready_);
      return false;
    }
    waitset_.Wait(std::chrono::milliseconds(100), fired);
  }
  return false;
}

std::string SupervisorNode::NotReadyYet() const {
  std::vector<std::string> absent, configuring;
  if (plant_.status && plant_.status->state == PlantState::kReady) {
    // ready
  } else if (plant_.status || plant_.seen) {
    configuring.push_back("plant");
  } else {
    absent.push_back("plant");
  }
  for (const VehicleSpec& v : scenario_.vehicles) {
    const std::optional<DroneState> st = fleet_.StateOf(v.id);
    if (st == DroneState::kReady) continue;
    if (st || fleet_.Busy(v.id)) {
      configuring.push_back(fmt::format("drone {}", v.id));
    } else {
      absent.push_back(fmt::format("drone {}", v.id));
    }
  }
  if (absent.empty() && configuring.empty()) {
    // Our readers must have matched every writer before START, or the first
    // (volatile) samples could be dropped on our side.
    const int n = static_cast<int>(scenario_.vehicles.size());
    if (tel_.MatchedWriters() >= n && truth_.MatchedWriters() >= 1) return "";
    configuring.push_back("(telemetry readers matching)");
  }
  std::vector<std::string> parts;
  if (!absent.empty()) parts.push_back(fmt::format("{} never appeared", fmt::join(absent, ", ")));
  if (!configuring.empty()) {
    parts.push_back(fmt::format("{} not ready for this run (configuring, or busy with another)",
                                fmt::join(configuring, ", ")));
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

}  // namespace shoal::app
