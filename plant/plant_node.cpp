#include "plant_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "app/process.hpp"
#include "dds/adapters.hpp"

namespace shoal::app {
namespace {

constexpr dds_attach_t kCmdToken = 1;
constexpr dds_attach_t kAcousticToken = 2;
constexpr dds_attach_t kRunControlToken = 3;
constexpr dds_attach_t kRecorderToken = 4;

std::chrono::nanoseconds Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

/// The q-quantile of v (reordered).
double QuantileInPlace(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::min<double>(v.size() - 1, q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

/// The q-quantile of values[from, end): through `scratch` (reserved for a
/// status period at configuration, so no allocation in the loop) while
/// running, in place once the run is over (from == 0).
double Percentile(std::vector<double>& values, size_t from, double q,
                  std::vector<double>& scratch) {
  if (from >= values.size()) return 0.0;
  if (from == 0) return QuantileInPlace(values, q);
  scratch.assign(values.begin() + static_cast<long>(from), values.end());
  return QuantileInPlace(scratch, q);
}

double Max(const std::vector<double>& values, size_t from) {
  return from >= values.size()
             ? 0.0
             : *std::max_element(values.begin() + static_cast<long>(from), values.end());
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

void PlantNode::PublishStatus(shoal_PlantState state, const std::string& detail) {
  shoal_PlantStatus s{};
  s.run_id = run_id_;
  s.step = world_ ? world_->step() : 0;
  s.stamp_ns = world_ ? std::llround(world_->time() * 1e9) : 0;
  s.state = state;
  s.misses = static_cast<std::int32_t>(misses_);
  s.rejected_samples = static_cast<std::int32_t>(rejects_.total());
  s.realtime = clock_ == ClockMode::kRealtime;
  s.rate_factor = rate_factor_;
  s.drones_ever_lost = static_cast<std::int32_t>(
      std::count_if(drones_.begin(), drones_.end(), [](const Drone& d) { return d.ever_lost; }));
  std::strncpy(s.detail, detail.c_str(), sizeof(s.detail) - 1);
  s.lost_drones = static_cast<std::int32_t>(
      std::count_if(drones_.begin(), drones_.end(), [](const Drone& d) { return d.lost; }));
  // While running, the figures of the last status period only: a quantile of
  // the whole run so far would cost O(run) every second inside the
  // realtime loop. Every other status (the final one) covers the whole run.
  const bool period_only = state == shoal_PLANT_RUNNING && world_ && world_->step() > 0;
  const size_t lat_from = period_only ? status_latency_from_ : 0;
  const size_t late_from = period_only ? status_lateness_from_ : 0;
  s.latency_samples = static_cast<std::int64_t>(latencies_us_.size());
  s.latency_p50_us = Percentile(latencies_us_, lat_from, 0.50, scratch_);
  s.latency_p99_us = Percentile(latencies_us_, lat_from, 0.99, scratch_);
  s.latency_max_us = Max(latencies_us_, lat_from);
  s.late_commands = static_cast<std::int32_t>(late_);
  s.start_lateness_p99_us = Percentile(start_lateness_us_, late_from, 0.99, scratch_);
  s.start_lateness_max_us = Max(start_lateness_us_, late_from);
  if (period_only) {
    status_latency_from_ = latencies_us_.size();
    status_lateness_from_ = start_lateness_us_.size();
  }
  const dds_return_t rc = status_.Write(s);
  if (rc < 0) spdlog::warn("PlantStatus write failed: {}", dds::RetcodeText(rc));
}

bool PlantNode::Configure(const shoal_RunControl& rc) {
  run_id_ = rc.run_id;
  clock_ = rc.clock == shoal_CLOCK_REALTIME ? ClockMode::kRealtime : ClockMode::kLockstep;
  rate_factor_ = rc.rate_factor > 0.0 ? rc.rate_factor : 1.0;
  drones_.clear();
  world_.reset();
  recorder_window_ = dds::RecorderWindow();
  recorder_waits_ = 0;
  recorder_wait_total_s_ = recorder_wait_max_s_ = 0.0;
  PublishStatus(shoal_PLANT_CONFIGURING, "configuring");
  try {
    scenario_ = LoadScenario(rc.scenario_path);
    world_.emplace(*scenario_);
  } catch (const std::exception& e) {
    spdlog::error("run {:#x}: cannot configure: {}", run_id_, e.what());
    PublishStatus(shoal_PLANT_ERROR, std::string("configure failed: ") + e.what());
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
  // Handshake: every drone's Measurement reader, every drone's command
  // writer and the supervisor's GroundTruth reader must have matched before
  // the first (volatile) sample is written.
  const auto deadline = std::chrono::steady_clock::now() + Seconds(opt_.match_timeout_s);
  for (;;) {
    std::vector<int> missing;
    for (const Drone& d : drones_)
      if (d.writer->MatchedReaders() < 1) missing.push_back(d.id);
    const bool cmds = cmd_.MatchedWriters() >= static_cast<int>(drones_.size()) &&
                      acoustic_.MatchedWriters() >= static_cast<int>(drones_.size());
    const bool sup = truth_.MatchedReaders() >= 1;
    if (missing.empty() && cmds && sup) break;
    // The supervisor may give up first (it names who is missing): honour its STOP.
    dds::Sample<shoal_RunControl> ctl;
    while (rc_.TakeOne(ctl) > 0) {
      if (ctl->run_id == run_id_ && ctl->command == shoal_RUN_STOP) stop_requested_ = true;
    }
    if (stop_requested_) {
      spdlog::info("run {:#x}: stopped by the supervisor while matching", run_id_);
      return false;
    }
    if (stop_ || std::chrono::steady_clock::now() > deadline) {
      std::string who;
      for (int id : missing) who += " drone " + std::to_string(id);
      if (!cmds) who += " (command or acoustic writers)";
      if (!sup) who += " supervisor";
      spdlog::error("run {:#x}: not matched within {} s:{}", run_id_, opt_.match_timeout_s, who);
      PublishStatus(shoal_PLANT_ERROR, "not matched:" + who);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  latencies_us_.clear();
  latencies_us_.reserve(scenario_->Steps() * drones_.size());
  start_lateness_us_.clear();
  start_lateness_us_.reserve(scenario_->Steps());
  // A status period (about 1 s of wall time) of samples, twice over.
  scratch_.clear();
  const double steps_per_wall_s = rate_factor_ / world_->control_period();
  scratch_.reserve(std::min<std::size_t>(
      scenario_->Steps() * drones_.size(),
      static_cast<std::size_t>(2.0 * steps_per_wall_s + 16.0) * drones_.size()));
  status_latency_from_ = status_lateness_from_ = 0;
  misses_ = late_ = 0;
  rejects_.Clear();
  active_leader_ = world_->active_leader();
  supervisor_gone_ = false;
  spdlog::info("run {:#x}: configured {} ({} vehicles, {} steps, {} clock), ready", run_id_,
               scenario_->name, drones_.size(), scenario_->Steps(),
               clock_ == ClockMode::kLockstep ? "lockstep" : "realtime");
  PublishStatus(shoal_PLANT_READY, "configured");
  return true;
}

void PlantNode::NoteAnswer(Drone& d) {
  if (!d.awaited) return;  // not awaited: its answers must not end the wait
  const bool now = d.got && d.acoustic_received >= d.acoustic_sent;
  if (now == d.answered) return;
  d.answered = now;  // a second command may say more acoustic messages are coming
  if (now) {
    ++answered_;
  } else {
    --answered_;
  }
}

void PlantNode::NoteReject(dds::Reject reason, const char* what, std::int32_t drone_id) {
  if (rejects_.Note(reason)) {
    spdlog::warn("{} for drone {} rejected: {} ({} so far: {})", what, drone_id,
                 dds::RejectName(reason), rejects_.total(), rejects_.Text());
  }
}

bool PlantNode::FromItsDrone(dds::DroneSenders& senders, const dds_sample_info_t& info,
                             std::int32_t drone_id, const char* what) {
  const int sender = senders.DroneOf(info.publication_handle);
  if (sender == drone_id) return true;
  if (rejects_.Note(dds::Reject::kSender)) {
    spdlog::warn("{} for drone {} written in {} rejected ({} so far)", what, drone_id,
                 dds::SenderText(sender), rejects_.count(dds::Reject::kSender));
  }
  return false;
}

void PlantNode::MarkLost(Drone& d, const std::string& why) {
  if (d.lost) return;
  d.lost = d.ever_lost = true;
  d.ZeroThrust();  // a silent drone's thrusters time out
  if (d.awaited) {
    --awaited_;
    if (d.answered) --answered_;
  }
  d.awaited = d.answered = false;
  world_->SetLost(d.index, true);
  std::string detail = "drone " + std::to_string(d.id) + " lost";
  spdlog::error("step {} (t = {:.2f} s): drone {} lost: {}", world_->step(), world_->time(), d.id,
                why);
  if (world_->active_leader() != active_leader_) {
    active_leader_ = world_->active_leader();
    if (active_leader_ != 0) {
      spdlog::warn("drone {} leads now: it receives the fix and the reference", active_leader_);
      detail += "; drone " + std::to_string(active_leader_) + " leads";
    } else {
      spdlog::error("the leader and every successor are lost: nobody has the reference");
      detail += "; nobody leads";
    }
  }
  PublishStatus(shoal_PLANT_RUNNING, detail);
}

void PlantNode::MarkBack(Drone& d) {
  if (!d.lost) return;
  d.lost = false;
  d.watchdog.Back();
  world_->SetLost(d.index, false);
  std::string detail = "drone " + std::to_string(d.id) + " back";
  spdlog::warn("step {} (t = {:.2f} s): drone {} answers again: awaited from the next step",
               world_->step(), world_->time(), d.id);
  if (world_->active_leader() != active_leader_) {
    active_leader_ = world_->active_leader();
    detail += "; drone " + std::to_string(active_leader_) + " leads";
  }
  PublishStatus(shoal_PLANT_RUNNING, detail);
}

void PlantNode::TakeInputs(std::uint64_t step) {
  const std::int64_t now = WallNs();
  cmd_senders_.Poll();
  acoustic_senders_.Poll();
  dds::SampleBuffer<shoal_ThrustCommand, 16> cmds;
  for (std::int32_t n; (n = cmd_.TakeInto(cmds)) > 0;) {
    for (std::int32_t i = 0; i < n; ++i) {
      const shoal_ThrustCommand& c = cmds[i];
      const dds_sample_info_t& info = cmds.info(i);
      if (!info.valid_data) {
        // The instance of a drone whose every command writer is gone (lost
        // its liveliness: the process died or stalls; or deleted it). Only
        // the drone's own writer may end its instance: a dispose from another
        // drone's partition is rejected like any sample from there.
        if (info.instance_state != DDS_ALIVE_INSTANCE_STATE &&
            FromItsDrone(cmd_senders_, info, c.drone_id, "end of a command instance")) {
          const int idx = world_->IndexOf(c.drone_id);
          if (idx >= 0 && !drones_[idx].lost) {
            // Cyclone disposes the instances of a writer that lost its
            // liveliness (autodispose), or leaves them without writers.
            MarkLost(drones_[idx], "its command writer lost liveliness (process gone?)");
          }
        }
        continue;
      }
      // The sender first: a sample from the wrong partition is counted
      // whatever run it claims to belong to.
      if (!FromItsDrone(cmd_senders_, info, c.drone_id, "command")) continue;
      if (c.run_id != run_id_) {
        NoteReject(dds::Reject::kRunId, "command", c.drone_id);
        continue;
      }
      const int idx = world_->IndexOf(c.drone_id);
      if (idx < 0) {
        NoteReject(dds::Reject::kUnknownId, "command", c.drone_id);
        continue;
      }
      if (const auto why = dds::CheckCommand(c, step)) {
        NoteReject(*why, "command", c.drone_id);
        continue;
      }
      dds::ThrustCommand cmd;
      dds::FromIdl(c, world_->control_period(), cmd);
      Drone& d = drones_[idx];
      // Back only once it flies: a restarted drone answers with zero-thrust
      // (invalid) commands while it is disarmed, and stays lost until armed.
      if (d.lost && cmd.valid) MarkBack(d);  // awaited again from the next step
      if (clock_ == ClockMode::kRealtime && d.published_wall_ns > 0 && cmd.step == step) {
        latencies_us_.push_back(static_cast<double>(now - d.published_wall_ns) * 1e-3);
      }
      if (!cmd.valid) d.ZeroThrust();  // a drone's failsafe: zero thrust at once
      if (cmd.step != step) {
        if (cmd.step < step) ++late_;
        continue;
      }
      if (cmd.valid) {  // saturated (or allocated) by the world
        d.tau = cmd.tau;
        d.tau_z = cmd.tau_z;
      }
      d.got = true;
      d.acoustic_sent = cmd.acoustic_sent;
      NoteAnswer(d);
    }
  }
  dds::Sample<shoal_AcousticOut> a;
  while (acoustic_.TakeOne(a) > 0) {
    if (!FromItsDrone(acoustic_senders_, a.info(), a->drone_id, "acoustic message")) continue;
    if (a->run_id != run_id_) {
      NoteReject(dds::Reject::kRunId, "acoustic message", a->drone_id);
      continue;
    }
    const int idx = world_->IndexOf(a->drone_id);
    if (idx < 0) {
      NoteReject(dds::Reject::kUnknownId, "acoustic message", a->drone_id);
      continue;
    }
    // Counted as received (the drone said it sent it) even when refused, so
    // the lockstep wait does not hang on it.
    ++drones_[idx].acoustic_received;
    NoteAnswer(drones_[idx]);
    if (const auto why = dds::CheckAcoustic(*a)) {
      NoteReject(*why, "acoustic message", a->drone_id);
      continue;
    }
    AcousticMessage msg;
    dds::FromIdl(*a, msg);
    acoustic_inbox_.emplace_back(idx, msg);
  }
}

void PlantNode::PublishTruth() {
  truth_records_.resize(static_cast<size_t>(world_->size()));
  for (int i = 0; i < world_->size(); ++i) {
    const VehicleTruth& t = world_->truth()[i];
    truth_records_[i] = {t.id, t.state, t.tau_applied, t.tau_applied_z};
  }
  shoal_GroundTruth& g = truth_sample_.get();
  dds::ToIdl(truth_records_, world_->step(), world_->time(), run_id_, g);
  const dds_return_t rc = truth_.Write(g);
  if (rc < 0) spdlog::warn("GroundTruth write failed: {}", dds::RetcodeText(rc));
}

void PlantNode::Step(bool realtime, std::int64_t window_end_ns) {
  const std::uint64_t k = world_->step();
  answered_ = awaited_ = 0;
  for (size_t i = 0; i < drones_.size(); ++i) {
    Drone& d = drones_[i];
    d.got = d.answered = false;
    // A lost drone still gets its measurements (a restarted process picks
    // them up and answers), but nobody waits for it in this step.
    d.awaited = !d.lost;
    if (d.awaited) ++awaited_;
    world_->Measure(static_cast<int>(i), m_);
    dds::ToIdl(m_, d.id, run_id_, wire_.get());
    d.published_wall_ns = WallNs();
    const dds_return_t rc = d.writer->Write(wire_.get());
    if (rc < 0)
      spdlog::warn("step {}: measurement to drone {} failed: {}", k, d.id, dds::RetcodeText(rc));
  }
  // Wait for every live drone's command for step k (and the acoustic messages
  // it says it sent), up to the timeout (lockstep) or the step's window
  // (realtime).
  const std::int64_t deadline =
      realtime ? window_end_ns : WallNs() + static_cast<std::int64_t>(opt_.step_timeout_s * 1e9);
  std::array<dds_attach_t, 4> fired{};
  for (;;) {
    TakeInputs(k);
    TakeRecorderStatus();  // its read condition is in the waitset: taken, it does not spin
    if (answered_ >= awaited_ || stop_) break;
    const std::int64_t left = deadline - WallNs();
    if (left <= 0) break;
    waitset_.Wait(static_cast<dds_duration_t>(left), fired);
    if (waitset_.WakeRequested()) break;
  }
  for (size_t i = 0; i < drones_.size(); ++i) {
    Drone& d = drones_[i];
    if (!d.awaited) {  // lost, or back since the step began: no miss counted
      world_->SetCommand(static_cast<int>(i), d.lost ? Vector3d::Zero() : d.tau,
                         d.lost ? 0.0 : d.tau_z);
      continue;
    }
    if (d.got || !stop_) Watch(d, k, d.watchdog.EndOfStep(d.got));
    world_->SetCommand(static_cast<int>(i), d.tau, d.tau_z);
  }
  // Relay acoustic messages in sender order (deterministic inbox order).
  std::stable_sort(acoustic_inbox_.begin(), acoustic_inbox_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [idx, msg] : acoustic_inbox_) world_->SendAcoustic(idx, msg);
  acoustic_inbox_.clear();
  PublishTruth();
  world_->Advance();
}

void PlantNode::Watch(Drone& d, std::uint64_t k, const CommandWatchdog::Outcome& o) {
  if (o.answers_again) {
    spdlog::warn("step {}: drone {} answers again after {} missed steps", k, d.id,
                 o.misses_in_a_row);
  }
  if (!o.miss) return;
  ++misses_;
  if (o.zero_thrust) d.ZeroThrust();
  if (o.tell_timeout) {
    spdlog::warn(
        "step {}: no command from drone {} for {:.3f} s: its thrust is zero "
        "until it answers (time-out {} of this run)",
        k, d.id, o.silent_s, o.timeouts);
  }
  if (o.lost) {
    MarkLost(d, "no command for " + std::to_string(o.misses_in_a_row) + " steps in a row");
  } else if (o.first_miss) {
    spdlog::warn("step {}: no command from drone {} within {} s, holding the last one", k, d.id,
                 opt_.step_timeout_s);
  }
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
    recorder_window_.Note(r->recorded_steps);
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
  dds::Sample<shoal_RunControl> rc;
  while (!stop_ && !stop_requested_) {
    waitset_.Wait(std::chrono::milliseconds(20), fired);
    if (waitset_.WakeRequested()) break;
    while (rc_.TakeOne(rc) > 0) {
      if (rc->run_id == run_id_ && rc->command == shoal_RUN_STOP) stop_requested_ = true;
    }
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
  dds::Sample<shoal_RunControl> rc;
  std::array<dds_attach_t, 4> fired{};
  while (!stop_) {
    while (rc_.TakeOne(rc) > 0) {
      if (rc->run_id == 0) continue;
      if (rc->command == shoal_RUN_CONFIGURE && rc->run_id != run_id_) {
        if (!Configure(*rc)) {
          world_.reset();  // never start a run that did not configure
          if (stop_requested_) return false;
        }
      } else if (rc->command == shoal_RUN_START && rc->run_id == run_id_ && world_) {
        return true;
      } else if (rc->command == shoal_RUN_STOP && rc->run_id == run_id_) {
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
  PublishStatus(shoal_PLANT_IDLE, "waiting for a run");
  if (!WaitForStart()) return stop_ ? 130 : 0;
  const bool realtime = clock_ == ClockMode::kRealtime;
  PublishStatus(shoal_PLANT_RUNNING, "running");
  spdlog::info("run {:#x}: start", run_id_);
  const std::uint64_t steps = scenario_->Steps();
  const double period_wall_s = world_->control_period() / rate_factor_;
  const std::int64_t t0 = WallNs();
  std::int64_t last_status = t0, last_supervisor_check = t0;
  dds::Sample<shoal_RunControl> rc;
  while (world_->step() < steps && !stop_) {
    const std::uint64_t k = world_->step();
    std::int64_t window_end = 0;
    if (realtime) {
      const std::int64_t start = t0 + static_cast<std::int64_t>(k * period_wall_s * 1e9);
      while (WallNs() < start && !stop_) {
        std::this_thread::sleep_for(std::chrono::nanoseconds(start - WallNs()));
      }
      start_lateness_us_.push_back(static_cast<double>(WallNs() - start) * 1e-3);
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
      PublishStatus(shoal_PLANT_RUNNING, detail);
    }
    while (rc_.TakeOne(rc) > 0) {
      if (rc->run_id == run_id_ && rc->command == shoal_RUN_STOP) stop_requested_ = true;
    }
    if (stop_requested_) break;
  }
  const bool completed = world_->step() >= steps;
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
    PublishStatus(shoal_PLANT_DONE, "completed");
  } else if (stop_) {
    PublishStatus(shoal_PLANT_INTERRUPTED, "interrupted");
  } else {
    PublishStatus(shoal_PLANT_ERROR, "stopped by the supervisor");
  }
  // Stay until the supervisor says STOP, so reliable samples still in flight
  // are delivered before our writers go away.
  const auto deadline = std::chrono::steady_clock::now() + Seconds(opt_.stop_timeout_s);
  std::array<dds_attach_t, 4> fired{};
  while (!stop_requested_ && !stop_ && std::chrono::steady_clock::now() < deadline) {
    waitset_.Wait(std::chrono::milliseconds(100), fired);
    while (rc_.TakeOne(rc) > 0) {
      if (rc->run_id == run_id_ && rc->command == shoal_RUN_STOP) stop_requested_ = true;
    }
    dds::Sample<shoal_ThrustCommand> c;
    while (cmd_.TakeOne(c) > 0) {
    }
    dds::Sample<shoal_AcousticOut> a;
    while (acoustic_.TakeOne(a) > 0) {
    }
  }
  if (stop_) return 130;
  return completed ? 0 : 1;
}

}  // namespace shoal::app
