// SPDX-License-Identifier: Apache-2.0
// One control step of the plant: each drone's measurement out, the drones'
// commands and acoustic messages in (checked, each from its own drone), the
// command watchdog's verdict on who did not answer, the acoustic relay, the
// ground truth out and the world advanced.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "app/process.hpp"
#include "dds/adapters.hpp"
#include "plant_node.hpp"

namespace shoal::app {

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
    TakeCommands(k);
    TakeAcoustic();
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

void PlantNode::TakeCommands(std::uint64_t step) {
  const std::int64_t now = WallNs();
  cmd_senders_.Poll();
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
        timing_.AddLatency(static_cast<double>(now - d.published_wall_ns) * 1e-3);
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
}

void PlantNode::TakeAcoustic() {
  acoustic_senders_.Poll();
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
  PublishStatus(PlantState::kRunning, detail);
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
  PublishStatus(PlantState::kRunning, detail);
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

void PlantNode::NoteReject(dds::Reject reason, const char* what, std::int32_t drone_id) {
  if (rejects_.Note(reason)) {
    spdlog::warn("{} for drone {} rejected: {} ({} so far: {})", what, drone_id,
                 dds::RejectName(reason), rejects_.total(), rejects_.Text());
  }
}

}  // namespace shoal::app
