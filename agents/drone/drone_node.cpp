// SPDX-License-Identifier: Apache-2.0
#include "drone_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <random>

#include "app/process.hpp"
#include "dds/adapters.hpp"
#include "scenario/onboard_config.hpp"

namespace shoal::app {
namespace {

constexpr dds_attach_t kMeasToken = 1;
constexpr dds_attach_t kRunControlToken = 2;
constexpr dds_attach_t kArmToken = 3;

std::uint64_t NewIncarnation() {
  std::random_device rd;
  const std::uint64_t r =
      (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(WallNs());
  return r == 0 ? 1 : r;
}

dds::QosOptions Lease(const DroneOptions& o) {
  return dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth};
}

}  // namespace

DroneNode::DroneNode(const DroneOptions& o)
    : opt_(o),
      participant_(o.domain, nullptr, "shoal-drone/" + std::to_string(o.id),
                   o.security ? &*o.security : nullptr),
      t_meas_(participant_, Lease(o)),
      t_cmd_(participant_, Lease(o)),
      t_acoustic_(participant_),
      t_tel_(participant_),
      t_status_(participant_, Lease(o)),
      t_rc_(participant_, Lease(o)),
      t_arm_(participant_, Lease(o)),
      own_pub_(participant_, {dds::DronePartition(o.id)}),
      own_sub_(participant_, {dds::DronePartition(o.id)}),
      meas_(own_sub_, t_meas_),
      cmd_(own_pub_, t_cmd_),
      acoustic_(own_pub_, t_acoustic_),
      tel_(own_pub_, t_tel_),
      status_(own_pub_, t_status_),
      rc_(participant_, t_rc_),
      arm_(own_sub_, t_arm_),
      waitset_(participant_),
      meas_cond_(meas_),
      rc_cond_(rc_),
      arm_cond_(arm_),
      incarnation_(NewIncarnation()) {
  waitset_.Attach(meas_cond_, kMeasToken);
  waitset_.Attach(rc_cond_, kRunControlToken);
  waitset_.Attach(arm_cond_, kArmToken);
}

void DroneNode::Wake() {
  stop_ = true;
  waitset_.Wake();
}

void DroneNode::PublishStatus(DroneState state, const std::string& detail) {
  state_ = state;
  if (&detail != &detail_) detail_ = detail;
  last_status_ns_ = WallNs();
  DroneStatusReport r;
  r.drone_id = opt_.id;
  r.run_id = run_id_;
  r.step = last_step_;
  r.t_s = static_cast<double>(last_step_) * control_period_s_;
  r.state = state;
  r.detail = detail;
  r.incarnation = incarnation_;
  r.ready_to_arm = state == DroneState::kDisarmed && ready_to_arm_;
  shoal_DroneStatus s{};
  dds::ToIdl(r, s);  // a detail over 64 characters is cut (it is for the logs)
  const dds_return_t rc = status_.Write(s);
  if (rc < 0) spdlog::warn("DroneStatus write failed: {}", dds::RetcodeText(rc));
}

void DroneNode::SetFlightState(DroneState state, const std::string& detail) {
  if (state == state_) return;
  if (state == DroneState::kRunning) {
    spdlog::info("step {}: {}", last_step_, detail);
  } else {
    spdlog::warn("step {}: {}", last_step_, detail);
  }
  PublishStatus(state, detail);
}

void DroneNode::NoteReject(dds::Reject reason, std::uint64_t step) {
  if (rejects_.Note(reason)) {
    spdlog::warn("step {}: measurement rejected: {} ({} so far: {})", step, dds::RejectName(reason),
                 rejects_.total(), rejects_.Text());
  }
}

bool DroneNode::Configure(const RunOrder& rc) {
  run_id_ = rc.run_id;
  ctrl_.reset();
  acoustic_sent_ = 0;
  measurements_ = foreign_measurements_ = 0;
  rejects_.Clear();
  started_ = armed_ = arm_requested_ = ready_to_arm_ = false;
  fresh_since_s_ = -1.0;
  plant_lost_ = supervisor_lost_ = false;
  last_measurement_ns_ = idle_since_ns_ = 0;
  realtime_ = rc.clock == ClockMode::kRealtime;
  rate_factor_ = rc.rate_factor > 0.0 && std::isfinite(rc.rate_factor) ? rc.rate_factor : 1.0;
  try {
    const Scenario s = LoadScenario(rc.scenario_path);
    ctrl_.emplace(MakeOnboardConfig(s, opt_.id));
    control_period_s_ = s.ControlPeriod();
    steps_ = s.Steps();
    faults_ = s.faults;
  } catch (const std::exception& e) {
    spdlog::error("run {:#x}: cannot configure: {}", run_id_, e.what());
    PublishStatus(DroneState::kFailsafe, std::string("configure failed: ") + e.what());
    return false;
  }
  // Handshake: the plant must read our commands and the supervisor our
  // telemetry before the first step (volatile samples are otherwise lost).
  const auto timeout = std::chrono::duration<double>(opt_.match_timeout_s);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout);
  // Both ends must have matched (discovery is not symmetric in time): a
  // reader that has not yet seen the writer drops what it sends.
  if (!cmd_.WaitForReaders(1, ns) || !acoustic_.WaitForReaders(1, ns) ||
      !tel_.WaitForReaders(1, ns) || !meas_.WaitForWriters(1, ns)) {
    spdlog::error("run {:#x}: plant or supervisor did not match within {} s", run_id_,
                  opt_.match_timeout_s);
    PublishStatus(DroneState::kFailsafe, "plant or supervisor not found");
    return false;
  }
  spdlog::info("run {:#x}: configured from {} ({}), ready", run_id_, rc.scenario_path,
               ctrl_->config().leader ? "leader" : "follower");
  return true;
}

void DroneNode::OnRunControl(const RunOrder& rc) {
  if (rc.run_id == 0) return;
  switch (rc.command) {
    case RunCommand::kConfigure: {
      if (rc.run_id == run_id_ && ctrl_) return;  // transient-local repeat
      if (InRun()) {
        if (rc.run_id != ignored_run_id_) {
          ignored_run_id_ = rc.run_id;
          spdlog::warn("run {:#x}: CONFIGURE ignored, still running run {:#x}", rc.run_id, run_id_);
        }
        return;
      }
      if (Configure(rc)) PublishStatus(DroneState::kReady, "configured");
      break;
    }
    case RunCommand::kStart:
      if (rc.run_id == run_id_ && ctrl_ && state_ == DroneState::kReady) {
        spdlog::info("run {:#x}: start", run_id_);
        started_ = armed_ = true;
        PublishStatus(DroneState::kRunning, "running");
      } else if (rc.run_id != run_id_ && !InRun()) {
        // A run in progress (this process was restarted, or started late):
        // join it disarmed, with the controller's initial adaptive state.
        spdlog::info("run {:#x}: in progress, joining disarmed", rc.run_id);
        if (Configure(rc)) {
          started_ = true;
          PublishStatus(DroneState::kDisarmed, "joined the run in progress, disarmed");
        }
      }
      break;
    case RunCommand::kStop:
      if (rc.run_id == run_id_) {
        spdlog::info(
            "run {:#x}: stop after step {}: {} measurements used, {} for other drones "
            "ignored, rejected: {}",
            run_id_, last_step_, measurements_, foreign_measurements_, rejects_.Text());
        PublishStatus(DroneState::kDone, "stopped by the supervisor");
        done_ = true;
      }
      break;
  }
}

void DroneNode::OnArm(const ArmOrder& a) {
  if (a.drone_id != opt_.id || a.run_id != run_id_ || a.incarnation != incarnation_ || !ctrl_) {
    return;  // another drone, run or process (an earlier incarnation's decision)
  }
  if (a.armed) {
    if (armed_) return;
    arm_requested_ = true;
    spdlog::info("run {:#x}: arm requested by the supervisor ({})", run_id_, a.reason);
  } else {
    arm_requested_ = false;
    if (!armed_) return;
    armed_ = false;
    ready_to_arm_ = false;
    fresh_since_s_ = -1.0;
    CommandZero();
    SetFlightState(DroneState::kDisarmed, std::string("disarmed by the supervisor: ") + a.reason);
  }
}

void DroneNode::CommandZero() {
  dds::ThrustCommand c;
  c.step = last_step_;
  c.t_s = static_cast<double>(last_step_) * control_period_s_;
  c.valid = false;
  c.acoustic_sent = acoustic_sent_;
  dds::ToIdl(c, opt_.id, run_id_, cmd_sample_);
  const dds_return_t rc = cmd_.Write(cmd_sample_);
  if (rc < 0) spdlog::warn("zero-thrust command write failed: {}", dds::RetcodeText(rc));
}

bool DroneNode::OnMeasurement(const shoal_Measurement& wire) {
  if (!Accept(wire)) return false;
  last_step_ = wire.step;
  ctrl_->Step(m_, out_);
  UpdateFlightState(wire.step);
  NoteSuccession(wire.step);
  Answer(wire.step, wire.stamp_ns);
  return true;
}

bool DroneNode::Accept(const shoal_Measurement& wire) {
  if (!ctrl_) return false;  // not configured
  if (wire.run_id != run_id_) {
    NoteReject(dds::Reject::kRunId, wire.step);
    return false;
  }
  if (wire.drone_id != opt_.id) {
    // The partition should make this impossible; never act on it.
    if (foreign_measurements_++ == 0) {
      spdlog::error("step {}: measurement for drone {} reached drone {}; ignored", wire.step,
                    wire.drone_id, opt_.id);
    }
    return false;
  }
  if (!started_) {
    // The plant writes only after START: the START sample is still in flight.
    started_ = armed_ = true;
    spdlog::info("run {:#x}: start", run_id_);  // (its first measurement came first)
    PublishStatus(DroneState::kRunning, "running");
  }
  ++measurements_;
  const dds::ConvertStatus cs = dds::FromIdl(wire, control_period_s_, m_);
  std::optional<dds::Reject> why;
  if (cs == dds::ConvertStatus::kTooManyElements) why = dds::Reject::kOversized;
  if (cs == dds::ConvertStatus::kBadTime) why = dds::Reject::kNonFinite;
  if (!why) why = dds::CheckMeasurement(m_);
  if (why) {
    // Never reaches the controller, and is not answered: a malformed sample
    // is no step (in lockstep the plant counts a miss if no good one came).
    NoteReject(*why, wire.step);
    --measurements_;
    return false;
  }
  return true;
}

void DroneNode::UpdateFlightState(std::uint64_t step) {
  const bool stale = (out_.mode & kModeStale) != 0;
  const bool fresh = !stale;
  if (!armed_) {
    const bool sees = out_.neighbours_used > 0 || out_.active_leader == opt_.id;
    if (fresh && sees) {
      if (fresh_since_s_ < 0.0) fresh_since_s_ = m_.t_s;
    } else {
      fresh_since_s_ = -1.0;
    }
    const bool ready = fresh_since_s_ >= 0.0 && m_.t_s - fresh_since_s_ >= faults_.rearm_fresh_s;
    if (ready && arm_requested_) {
      armed_ = true;
      ctrl_->ResetAdaptation();
      SetFlightState(DroneState::kRunning, "armed by the supervisor");
    } else if (ready != ready_to_arm_ || state_ != DroneState::kDisarmed) {
      ready_to_arm_ = ready;
      PublishStatus(DroneState::kDisarmed, ready ? "fresh data, ready to arm" : "disarmed");
      spdlog::info("step {}: disarmed, {}", step, ready ? "ready to arm" : "waiting for data");
    }
  } else if (stale) {
    if (state_ != DroneState::kStale)
      SetFlightState(DroneState::kStale,
                     fmt::format("own-state data {:.3f} s old: zero thrust", out_.own_age_s));
  } else if (fresh && state_ != DroneState::kRunning) {
    SetFlightState(DroneState::kRunning,
                   state_ == DroneState::kFailsafe ? "the plant is back" : "fresh data again");
  }
}

void DroneNode::NoteSuccession(std::uint64_t step) {
  // Took over the lead (the leader was lost): said once, in the status.
  if ((out_.mode & kModeSuccessor) && armed_ && state_ == DroneState::kRunning &&
      drone_detail_leading_ != out_.active_leader) {
    drone_detail_leading_ = out_.active_leader;
    spdlog::warn("step {}: the leader is lost: drone {} takes over the reference", step, opt_.id);
    PublishStatus(DroneState::kRunning, "leading: took over the reference");
  }
}

void DroneNode::Answer(std::uint64_t step, std::int64_t measurement_stamp_ns) {
  const bool fresh = (out_.mode & kModeStale) == 0;
  const bool thrust = armed_ && fresh && state_ == DroneState::kRunning;
  if (out_.send_acoustic && thrust) {
    const AcousticMessage a{opt_.id, m_.t_s, out_.acoustic.formation_scale};
    dds::ToIdl(a, step, opt_.id, run_id_, acoustic_sample_);
    if (acoustic_.Write(acoustic_sample_) >= 0) ++acoustic_sent_;
  }
  if (!thrust) ctrl_->WithholdLastCommand();  // zero thrust goes out, not the law's command

  dds::ThrustCommand c;
  c.step = step;
  c.t_s = m_.t_s;
  c.tau = thrust ? out_.tau : Vector3d::Zero();
  c.tau_z = thrust ? out_.tau_z : 0.0;
  // Not valid: zero thrust at once (stale, rejected, disarmed).
  c.valid = thrust && (out_.mode & kModeInvalidInput) == 0;
  c.measurement_stamp_ns = measurement_stamp_ns;
  c.acoustic_sent = acoustic_sent_;
  dds::ToIdl(c, opt_.id, run_id_, cmd_sample_);
  const dds_return_t rc = cmd_.Write(cmd_sample_);
  if (rc < 0) spdlog::warn("step {}: command write failed: {}", step, dds::RetcodeText(rc));

  report_.step = step;
  report_.t_s = m_.t_s;
  report_.out = out_;
  report_.out.tau = c.tau;
  report_.out.tau_z = c.tau_z;
  report_.out.mode = out_.mode | (armed_ ? 0 : kModeDisarmed);
  report_.measurements = measurements_;
  report_.foreign_measurements = foreign_measurements_;
  report_.rejected_samples = rejects_.total();
  dds::ToIdl(report_, opt_.id, run_id_, tel_sample_);
  tel_.Write(tel_sample_);
}

void DroneNode::Watch() {
  // The plant: its Measurement writer for this drone.
  dds_liveliness_changed_status_t live{};
  if (meas_.LivelinessChanged(live) == DDS_RETCODE_OK) {
    const bool alive = live.alive_count > 0;
    if (alive != plant_alive_) {
      plant_alive_ = alive;
      if (!alive && InRun() && !plant_lost_) {
        plant_lost_ = true;
        CommandZero();
        SetFlightState(DroneState::kFailsafe, "the plant lost liveliness: zero thrust");
      } else if (alive && plant_lost_) {
        plant_lost_ = false;
        spdlog::info("the plant's writer is alive again");
      }
    }
  }
  // The supervisor: its RunControl writer.
  if (rc_.LivelinessChanged(live) == DDS_RETCODE_OK) {
    const bool alive = live.alive_count > 0;
    if (alive != supervisor_alive_) {
      supervisor_alive_ = alive;
      const bool hold = faults_.on_supervisor_loss == FaultSpec::SupervisorLoss::kHold;
      if (!alive && InRun()) {
        supervisor_lost_ = true;
        spdlog::warn("step {}: the supervisor lost liveliness: {}", last_step_,
                     hold ? "holding the reference (policy hold)" : "the mission goes on");
        if (hold && ctrl_) ctrl_->HoldReference(true);
        PublishStatus(state_, hold ? "supervisor lost: holding" : "supervisor lost: going on");
      } else if (alive && supervisor_lost_) {
        supervisor_lost_ = false;
        spdlog::info("step {}: a supervisor is back", last_step_);
        if (ctrl_) ctrl_->HoldReference(false);
        PublishStatus(state_, "supervisor back");
      }
    }
  }
  // Realtime: silence is stale data too. The silence limit is the stale
  // limit at real time (rate 1) whatever the rate: a plant running faster
  // than real time that is a few ms late has not left a vehicle without data
  // longer than a real one would be. In lockstep the run clock stops while
  // the plant waits, so data cannot age in run time (the own-state stamp
  // still can, through its channel; the plant's loss detection covers the rest).
  const bool last_step_done = steps_ > 0 && last_step_ + 1 >= steps_;  // the run is over
  if (realtime_ && armed_ && state_ == DroneState::kRunning && last_measurement_ns_ > 0 &&
      measurements_ > 0 && !last_step_done) {
    const double limit_s =
        faults_.stale_after_periods * control_period_s_ / std::min(rate_factor_, 1.0);
    const double age_s = static_cast<double>(WallNs() - last_measurement_ns_) * 1e-9;
    if (age_s > limit_s) {
      CommandZero();
      SetFlightState(DroneState::kStale,
                     fmt::format("no measurement for {:.3f} s: zero thrust", age_s));
    }
  }
}

void DroneNode::TakeControl() {
  while (rc_.TakeOne(rc_sample_) > 0) {
    const shoal_RunControl& rc = *rc_sample_;
    if (dds::FromIdl(rc, order_) == dds::ConvertStatus::kOk) {
      OnRunControl(order_);
    } else {
      spdlog::warn("RunControl of run {:#x} rejected: command {} or clock {} is not in the IDL",
                   rc.run_id, static_cast<int>(rc.command), static_cast<int>(rc.clock));
    }
  }
  while (arm_.TakeOne(arm_sample_) > 0) {
    dds::FromIdl(*arm_sample_, arm_order_);
    OnArm(arm_order_);
  }
}

int DroneNode::Run() {
  PublishStatus(DroneState::kStarting, "waiting for run control");
  spdlog::info("drone {} up on domain {}, waiting for run control", opt_.id, opt_.domain);
  dds::Sample<shoal_Measurement> m;
  std::array<dds_attach_t, 4> fired{};
  while (!done_ && !stop_) {
    // While flying, wake at least once per control period (wall clock in
    // realtime) to notice stale data and dead peers in time.
    const double period_wall_s = realtime_ ? control_period_s_ / std::min(rate_factor_, 1.0) : 0.05;
    const auto wait = InRun() ? std::chrono::duration<double>(std::min(period_wall_s, 0.05))
                              : std::chrono::duration<double>(0.5);
    const std::int32_t n =
        waitset_.Wait(std::chrono::duration_cast<std::chrono::nanoseconds>(wait), fired);
    if (n < 0) {
      spdlog::error("waitset: {}", dds::RetcodeText(n));
      return 1;
    }
    TakeControl();
    while (!done_ && meas_.TakeOne(m) > 0) {
      if (OnMeasurement(*m)) last_measurement_ns_ = WallNs();
    }
    if (done_) break;
    Watch();
    if (InRun()) {
      // A heartbeat: the current state once a second, so the supervisor
      // hears a drone that stalled and resumed without a change of state.
      if (WallNs() - last_status_ns_ > 1'000'000'000) PublishStatus(state_, detail_);
      if (idle_since_ns_ == 0) idle_since_ns_ = WallNs();
      const std::int64_t since = std::max(idle_since_ns_, last_measurement_ns_);
      const double idle_s = static_cast<double>(WallNs() - since) * 1e-9;
      if (idle_s > opt_.idle_timeout_s) {
        spdlog::error(
            "run {:#x}: no measurement for {:.1f} s after step {}: plant or run gone, "
            "stopping",
            run_id_, idle_s, last_step_);
        PublishStatus(DroneState::kFailsafe, "no measurement, plant gone?");
        return 1;
      }
    }
  }
  if (stop_ && !done_) {
    spdlog::info("signal: stopping");
    PublishStatus(DroneState::kDone, "interrupted");
    return 130;
  }
  return exit_code_;
}

}  // namespace shoal::app
