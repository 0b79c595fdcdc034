// SPDX-License-Identifier: Apache-2.0
#include "plant_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "app/process.hpp"
#include "dds/adapters.hpp"
#include "dds/raw_tap.hpp"

namespace shoal::app {
namespace {

constexpr dds_attach_t kCmdToken = 1;
constexpr dds_attach_t kAcousticToken = 2;
constexpr dds_attach_t kRunControlToken = 3;
constexpr dds_attach_t kRecorderToken = 4;

std::chrono::nanoseconds Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

PlantNode::PlantNode(const PlantOptions& o)
    : opt_(o),
      participant_(o.domain, nullptr, "shoal-plant", o.security ? &*o.security : nullptr),
      t_meas_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_cmd_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_acoustic_(participant_),
      t_truth_(participant_),
      t_status_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_rc_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_recorder_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      drones_sub_(participant_, {dds::kAllDronesPartition}),
      cmd_(drones_sub_, t_cmd_),
      acoustic_(drones_sub_, t_acoustic_),
      truth_(participant_, t_truth_),
      status_(participant_, t_status_),
      rc_(participant_, t_rc_),
      recorder_(participant_, t_recorder_),
      waitset_(participant_),
      cmd_cond_(cmd_),
      acoustic_cond_(acoustic_),
      rc_cond_(rc_),
      recorder_cond_(recorder_) {
  waitset_.Attach(cmd_cond_, kCmdToken);
  waitset_.Attach(acoustic_cond_, kAcousticToken);
  waitset_.Attach(rc_cond_, kRunControlToken);
  waitset_.Attach(recorder_cond_, kRecorderToken);
}

void PlantNode::Wake() {
  stop_ = true;
  waitset_.Wake();
}

void PlantNode::PublishStatus(PlantState state, const std::string& detail) {
  PlantStatusReport s;
  s.run_id = run_id_;
  s.step = world_ ? world_->step() : 0;
  s.t_s = world_ ? world_->time() : 0.0;
  s.state = state;
  s.misses = misses_;
  s.detail = detail;
  s.rejected_samples = static_cast<long>(rejects_.total());
  s.clock = clock_;
  s.rate_factor = rate_factor_;
  s.drones_ever_lost =
      std::count_if(drones_.begin(), drones_.end(), [](const Drone& d) { return d.ever_lost; });
  s.lost_drones =
      std::count_if(drones_.begin(), drones_.end(), [](const Drone& d) { return d.lost; });
  // While running, the figures of the last status period only; every other
  // status (the final one) covers the whole run (sim/loop_timing.hpp).
  const bool period_only = state == PlantState::kRunning && world_ && world_->step() > 0;
  const LoopTiming::Figures f = period_only ? timing_.Period() : timing_.Whole();
  s.latency_samples = static_cast<std::int64_t>(timing_.latency_samples());
  s.latency_p50_us = f.latency_p50_us;
  s.latency_p99_us = f.latency_p99_us;
  s.latency_max_us = f.latency_max_us;
  s.late_commands = late_;
  s.start_lateness_p99_us = f.start_lateness_p99_us;
  s.start_lateness_max_us = f.start_lateness_max_us;
  shoal_PlantStatus wire{};
  dds::ToIdl(s, wire);  // a detail over 128 characters is cut (it is for the logs)
  const dds_return_t rc = status_.Write(wire);
  if (rc < 0) spdlog::warn("PlantStatus write failed: {}", dds::RetcodeText(rc));
}

bool PlantNode::Configure(const RunOrder& rc) {
  run_id_ = rc.run_id;
  clock_ = rc.clock;
  rate_factor_ = rc.rate_factor > 0.0 ? rc.rate_factor : 1.0;
  drones_.clear();
  world_.reset();
  recorder_window_ = dds::RecorderWindow();
  recorder_waits_ = 0;
  recorder_wait_total_s_ = recorder_wait_max_s_ = 0.0;
  PublishStatus(PlantState::kConfiguring, "configuring");
  try {
    scenario_ = LoadScenario(rc.scenario_path);
    world_.emplace(*scenario_);
  } catch (const std::exception& e) {
    spdlog::error("run {:#x}: cannot configure: {}", run_id_, e.what());
    PublishStatus(PlantState::kError, std::string("configure failed: ") + e.what());
    return false;
  }
  for (const VehicleSpec& v : scenario_->vehicles) {
    Drone d;
    d.id = v.id;
    d.index = static_cast<int>(drones_.size());
    d.watchdog = CommandWatchdog({clock_ == ClockMode::kRealtime, world_->control_period(),
                                  opt_.thrust_timeout_s, opt_.lost_after_misses});
    d.pub = std::make_unique<dds::Publisher>(participant_,
                                             std::vector<std::string>{dds::DronePartition(v.id)});
    d.writer = std::make_unique<dds::Writer<shoal_Measurement>>(*d.pub, t_meas_);
    drones_.push_back(std::move(d));
  }
  if (!WaitMatched()) return false;
  // A status period (about 1 s of wall time) of samples, twice over.
  const double steps_per_wall_s = rate_factor_ / world_->control_period();
  timing_.Reserve(scenario_->Steps() * drones_.size(), scenario_->Steps(),
                  std::min<std::size_t>(
                      scenario_->Steps() * drones_.size(),
                      static_cast<std::size_t>(2.0 * steps_per_wall_s + 16.0) * drones_.size()));
  misses_ = late_ = 0;
  rejects_.Clear();
  active_leader_ = world_->active_leader();
  supervisor_gone_ = false;
  spdlog::info("run {:#x}: configured {} ({} vehicles, {} steps, {} clock), ready", run_id_,
               scenario_->name, drones_.size(), scenario_->Steps(),
               clock_ == ClockMode::kLockstep ? "lockstep" : "realtime");
  PublishStatus(PlantState::kReady, "configured");
  return true;
}

bool PlantNode::WaitMatched() {
  const auto deadline = std::chrono::steady_clock::now() + Seconds(opt_.match_timeout_s);
  for (;;) {
    std::vector<int> missing;
    // Observers (recorders, viewers: dds/raw_tap.hpp) do not count as the
    // drone or the supervisor.
    for (const Drone& d : drones_)
      if (dds::CountActiveReaders(d.writer->handle()) < 1) missing.push_back(d.id);
    const bool cmds = cmd_.MatchedWriters() >= static_cast<int>(drones_.size()) &&
                      acoustic_.MatchedWriters() >= static_cast<int>(drones_.size());
    const bool sup = dds::CountActiveReaders(truth_.handle()) >= 1;
    if (missing.empty() && cmds && sup) return true;
    // The supervisor may give up first (it names who is missing): honour its STOP.
    if (TakeStop()) {
      spdlog::info("run {:#x}: stopped by the supervisor while matching", run_id_);
      return false;
    }
    if (stop_ || std::chrono::steady_clock::now() > deadline) {
      std::string who;
      for (int id : missing) who += " drone " + std::to_string(id);
      if (!cmds) who += " (command or acoustic writers)";
      if (!sup) who += " supervisor";
      spdlog::error("run {:#x}: not matched within {} s:{}", run_id_, opt_.match_timeout_s, who);
      PublishStatus(PlantState::kError, "not matched:" + who);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool PlantNode::TakeStop() {
  while (rc_.TakeOne(rc_sample_) > 0) {
    if (dds::FromIdl(*rc_sample_, order_) != dds::ConvertStatus::kOk) continue;
    if (order_.run_id == run_id_ && order_.command == RunCommand::kStop) stop_requested_ = true;
  }
  return stop_requested_;
}

void PlantNode::WatchSupervisor() {
  // Its RunControl writer's liveliness: seen within the lease (its readers
  // stay matched until the 10 s participant lease ends).
  dds_liveliness_changed_status_t live{};
  if (rc_.LivelinessChanged(live) != DDS_RETCODE_OK) return;
  const bool gone = live.alive_count == 0;
  if (gone == supervisor_gone_) return;
  supervisor_gone_ = gone;
  // Without a supervisor the mission goes on (the leader may hold, per the
  // scenario's policy); a new supervisor can attach and record.
  if (gone) {
    spdlog::warn(
        "step {} (t = {:.2f} s): the supervisor is gone (its run control lost "
        "liveliness): the run goes on",
        world_->step(), world_->time());
  } else {
    spdlog::info("step {} (t = {:.2f} s): a supervisor is back", world_->step(), world_->time());
  }
}

void PlantNode::TakeRecorderStatus() {
  dds::Sample<shoal_RecorderStatus> r;
  while (recorder_.TakeOne(r) > 0) {
    if (r->run_id != run_id_) continue;  // another run's recorder: not ours to wait for
    const std::uint64_t published = world_ ? world_->step() : 0;
    if (const auto why = dds::CheckRecorderStatus(*r, published)) {
      if (rejects_.Note(*why)) {
        spdlog::warn("recorder status rejected ({}): {} steps recorded, {} published",
                     dds::RejectName(*why), r->recorded_steps, published);
      }
      continue;
    }
    dds::FromIdl(*r, progress_);
    recorder_window_.Note(progress_.recorded_steps);
  }
}

void PlantNode::WaitForRecorder(std::uint64_t k) {
  TakeRecorderStatus();
  if (supervisor_gone_) recorder_window_.Forget();  // the recorder is the supervisor
  if (!recorder_window_.MustWait(k)) return;
  const std::int64_t t0 = WallNs();
  std::int64_t moved = t0;  // wall clock of the recorder's last progress
  std::uint64_t seen = recorder_window_.recorded();
  std::array<dds_attach_t, 4> fired{};
  while (!stop_ && !stop_requested_) {
    waitset_.Wait(std::chrono::milliseconds(20), fired);
    if (waitset_.WakeRequested()) break;
    TakeStop();
    WatchSupervisor();
    if (supervisor_gone_) {
      recorder_window_.Forget();
      break;
    }
    TakeRecorderStatus();
    if (!recorder_window_.MustWait(k)) break;
    if (recorder_window_.recorded() != seen) {
      seen = recorder_window_.recorded();
      moved = WallNs();
    } else if (static_cast<double>(WallNs() - moved) * 1e-9 > opt_.recorder_wait_s) {
      spdlog::warn(
          "step {}: the recorder has not moved from step {} for {:.1f} s: the run goes "
          "on without waiting for it (it may lose steps, which it counts)",
          k, seen, opt_.recorder_wait_s);
      recorder_window_.GiveUp();
      break;
    }
  }
  const double waited = static_cast<double>(WallNs() - t0) * 1e-9;
  ++recorder_waits_;
  recorder_wait_total_s_ += waited;
  recorder_wait_max_s_ = std::max(recorder_wait_max_s_, waited);
}

bool PlantNode::WaitForStart() {
  std::array<dds_attach_t, 4> fired{};
  while (!stop_) {
    while (rc_.TakeOne(rc_sample_) > 0) {
      if (dds::FromIdl(*rc_sample_, order_) != dds::ConvertStatus::kOk || order_.run_id == 0)
        continue;
      if (order_.command == RunCommand::kConfigure && order_.run_id != run_id_) {
        if (!Configure(order_)) {
          world_.reset();  // never start a run that did not configure
          if (stop_requested_) return false;
        }
      } else if (order_.command == RunCommand::kStart && order_.run_id == run_id_ && world_) {
        return true;
      } else if (order_.command == RunCommand::kStop && order_.run_id == run_id_) {
        stop_requested_ = true;
        return false;
      }
    }
    // Drain commands that may arrive before START (none should).
    waitset_.Wait(std::chrono::milliseconds(200), fired);
    if (waitset_.WakeRequested()) break;
  }
  return false;
}

int PlantNode::Run() {
  spdlog::info("plant up on domain {}, waiting for run control", opt_.domain);
  PublishStatus(PlantState::kIdle, "waiting for a run");
  if (!WaitForStart()) return stop_ ? 130 : 0;
  PublishStatus(PlantState::kRunning, "running");
  spdlog::info("run {:#x}: start", run_id_);
  const std::int64_t t0 = WallNs();
  Fly(t0);
  const bool completed = world_->step() >= scenario_->Steps();
  const double wall = static_cast<double>(WallNs() - t0) * 1e-9;
  spdlog::info("run {:#x}: {} after {} steps ({:.3f} s simulated in {:.3f} s wall), {} misses",
               run_id_, completed ? "done" : "stopped", world_->step(), world_->time(), wall,
               misses_);
  if (recorder_waits_ > 0) {
    spdlog::info(
        "run {:#x}: held back {} times for the recorder, {:.3f} s in all (longest "
        "{:.3f} s)",
        run_id_, recorder_waits_, recorder_wait_total_s_, recorder_wait_max_s_);
  }
  if (completed) {
    PublishStatus(PlantState::kDone, "completed");
  } else if (stop_) {
    PublishStatus(PlantState::kInterrupted, "interrupted");
  } else {
    PublishStatus(PlantState::kError, "stopped by the supervisor");
  }
  Linger();
  if (stop_) return 130;
  return completed ? 0 : 1;
}

void PlantNode::Fly(std::int64_t t0) {
  const bool realtime = clock_ == ClockMode::kRealtime;
  const std::uint64_t steps = scenario_->Steps();
  const double period_wall_s = world_->control_period() / rate_factor_;
  std::int64_t last_status = t0, last_supervisor_check = t0;
  while (world_->step() < steps && !stop_) {
    const std::uint64_t k = world_->step();
    std::int64_t window_end = 0;
    if (realtime) {
      const std::int64_t start = t0 + static_cast<std::int64_t>(k * period_wall_s * 1e9);
      while (WallNs() < start && !stop_) {
        std::this_thread::sleep_for(std::chrono::nanoseconds(start - WallNs()));
      }
      timing_.AddStartLateness(static_cast<double>(WallNs() - start) * 1e-3);
      // Commands must arrive within the first half of the period to act in it.
      window_end = start + static_cast<std::int64_t>(0.5 * period_wall_s * 1e9);
    }
    if (!realtime) WaitForRecorder(k);
    if (stop_ || stop_requested_) break;
    Step(realtime, window_end);
    if (WallNs() - last_supervisor_check > 50'000'000) {
      last_supervisor_check = WallNs();
      WatchSupervisor();
    }
    if (WallNs() - last_status > 1'000'000'000) {
      last_status = WallNs();
      std::string detail = "running";
      for (const Drone& d : drones_)
        if (d.lost) detail += (detail == "running" ? ", lost: " : " ") + std::to_string(d.id);
      PublishStatus(PlantState::kRunning, detail);
    }
    if (TakeStop()) break;
  }
}

void PlantNode::Linger() {
  // Stay until the supervisor says STOP, so reliable samples still in flight
  // are delivered before our writers go away.
  const auto deadline = std::chrono::steady_clock::now() + Seconds(opt_.stop_timeout_s);
  std::array<dds_attach_t, 4> fired{};
  dds::Sample<shoal_ThrustCommand> c;
  dds::Sample<shoal_AcousticOut> a;
  while (!stop_requested_ && !stop_ && std::chrono::steady_clock::now() < deadline) {
    waitset_.Wait(std::chrono::milliseconds(100), fired);
    TakeStop();
    while (cmd_.TakeOne(c) > 0) {
    }
    while (acoustic_.TakeOne(a) > 0) {
    }
  }
}

}  // namespace shoal::app
