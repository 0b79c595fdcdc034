#include "supervisor_node.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <thread>

#include "app/process.hpp"
#include "control/leadership.hpp"
#include "control/onboard_controller.hpp"
#include "sim/harness.hpp"
#include "sim/verdict.hpp"

namespace shoal::app {
namespace {

constexpr dds_attach_t kTruth = 1, kTel = 2, kDroneStatus = 3, kPlantStatus = 4;
/// How long (wall clock) a silent stream is waited for before its steps are
/// written without it (sim/step_join.hpp). Wall time, not steps: a lockstep
/// run makes thousands of steps per second, and a sample repaired by a DDS
/// retransmission arrives tens of milliseconds late.
constexpr std::int64_t kJoinWaitNs = 2'000'000'000;
/// After the plant's liveliness is lost, how long (wall clock) the run waits
/// for it to speak again before it ends: a machine that stalls every process
/// for longer than the lease must not end a run whose plant is alive.
constexpr std::int64_t kPlantLossGraceNs = 1'000'000'000;
/// How often (recorded steps) the recorder tells the plant how far it is:
/// far inside the plant's 1024-step window, about 25 times a second in a
/// lockstep run.
constexpr std::uint64_t kReportEverySteps = 64;

std::uint64_t NewRunId() {
  std::random_device rd;
  const std::uint64_t r =
      (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(WallNs());
  return r == 0 ? 1 : r;
}

const char* StateName(shoal_DroneState s) {
  switch (s) {
    case shoal_DRONE_STARTING:
      return "STARTING";
    case shoal_DRONE_READY:
      return "READY";
    case shoal_DRONE_RUNNING:
      return "RUNNING";
    case shoal_DRONE_STALE:
      return "STALE";
    case shoal_DRONE_FAILSAFE:
      return "FAILSAFE";
    case shoal_DRONE_DONE:
      return "DONE";
    case shoal_DRONE_DISARMED:
      return "DISARMED";
  }
  return "?";
}

/// The scenario with the command line's overrides applied (before anything,
/// the metrics included, reads it).
Scenario LoadForRun(const SupervisorOptions& o) {
  Scenario s = LoadScenario(o.scenario_path);
  if (o.clock) s.clock = *o.clock;
  return s;
}

}  // namespace

SupervisorNode::SupervisorNode(const SupervisorOptions& o)
    : opt_(o),
      scenario_(LoadForRun(o)),
      run_id_(NewRunId()),
      metrics_(scenario_),
      participant_(o.domain, nullptr, "shoal-supervisor", o.security ? &*o.security : nullptr),
      t_truth_(participant_),
      t_tel_(participant_),
      t_dstatus_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_pstatus_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_rc_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      t_recorder_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}),
      drones_sub_(participant_, {dds::kAllDronesPartition}),
      truth_(participant_, t_truth_, dds::RecordingQos(dds::kRecorderReaderDepth)),
      tel_(drones_sub_, t_tel_, dds::RecordingQos(dds::kRecorderReaderDepth)),
      dstatus_(drones_sub_, t_dstatus_),
      pstatus_(participant_, t_pstatus_),
      rc_(participant_, t_rc_),
      recorder_(participant_, t_recorder_),
      waitset_(participant_),
      truth_cond_(truth_),
      tel_cond_(tel_),
      dstatus_cond_(dstatus_),
      pstatus_cond_(pstatus_),
      join_(scenario_.vehicles.size(), kJoinWaitNs),
      t_arm_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}) {
  created_ns_ = WallNs();
  for (size_t k = 0; k < scenario_.vehicles.size(); ++k) {
    index_of_[scenario_.vehicles[k].id] = static_cast<int>(k);
    if (scenario_.vehicles[k].leader) leader_index_ = static_cast<int>(k);
  }
  samples_.resize(scenario_.vehicles.size());
  for (const VehicleSpec& v : scenario_.vehicles) {
    arm_pubs_.push_back(std::make_unique<dds::Publisher>(
        participant_, std::vector<std::string>{dds::DronePartition(v.id)}));
    arm_writers_.push_back(
        std::make_unique<dds::Writer<shoal_ArmCommand>>(*arm_pubs_.back(), t_arm_));
  }
  leading_ = scenario_.LeaderId();
  inputs_.resize(scenario_.vehicles.size());
  waitset_.Attach(truth_cond_, kTruth);
  waitset_.Attach(tel_cond_, kTel);
  waitset_.Attach(dstatus_cond_, kDroneStatus);
  waitset_.Attach(pstatus_cond_, kPlantStatus);

  out_dir_ = opt_.out_dir;
  std::filesystem::create_directories(out_dir_);
  events_.open(out_dir_ + "/events.log");
  if (!events_) throw std::runtime_error("cannot write '" + out_dir_ + "/events.log'");
  csv_ = std::make_unique<TelemetryWriter>(out_dir_ + "/telemetry.csv");
  WriteScene(scenario_, out_dir_ + "/scene.json");
}

void SupervisorNode::Wake() {
  stop_ = true;
  waitset_.Wake();
}

void SupervisorNode::Event(const std::string& what) {
  const double t =
      any_truth_ ? static_cast<double>(last_truth_step_) * scenario_.ControlPeriod() : 0.0;
  events_ << fmt::format("{:10.3f} {}\n", t, what);
  events_.flush();
  if (event_log_.size() < 1000) {
    event_log_.push_back({t, static_cast<double>(WallNs() - created_ns_) * 1e-9, what});
  }
  spdlog::info("{}", what);
}

SupervisorNode::StepRecord& SupervisorNode::At(std::uint64_t step) {
  StepRecord& r = pending_[step];
  if (r.rows.empty()) r.rows.resize(scenario_.vehicles.size());
  return r;
}

void SupervisorNode::TakeStatus() {
  dstatus_senders_.Poll();
  dds::SampleBuffer<shoal_DroneStatus, 16> ds;
  for (std::int32_t n; (n = dstatus_.TakeInto(ds)) > 0;) {
    for (std::int32_t i = 0; i < n; ++i) {
      const shoal_DroneStatus& s = ds[i];
      const dds_sample_info_t& info = ds.info(i);
      if (!info.valid_data) {
        // No writer left (its liveliness lost: Cyclone disposes or leaves
        // the instance without writers).
        // Only the drone's own writer may end its instance (a dispose from
        // another drone's partition is rejected).
        if (info.instance_state != DDS_ALIVE_INSTANCE_STATE && index_of_.count(s.drone_id) &&
            drone_state_[s.drone_id] != shoal_DRONE_DONE &&
            FromItsDrone(dstatus_senders_, info, s.drone_id, "end of a status instance")) {
          Event(fmt::format("drone {} lost liveliness (process gone?)", s.drone_id));
          if (drone_state_.count(s.drone_id) && !busy_.count(s.drone_id)) DroneLost(s.drone_id);
        }
        continue;
      }
      if (!FromItsDrone(dstatus_senders_, info, s.drone_id, "status")) continue;
      if (!index_of_.count(s.drone_id)) {
        if (rejects_.Note(dds::Reject::kUnknownId))
          Event(fmt::format("status from unknown drone id {} ignored", s.drone_id));
        continue;
      }
      if (s.run_id != run_id_ && s.state != shoal_DRONE_STARTING) {
        busy_.insert(s.drone_id);  // alive, but in another run
        continue;
      }
      // A new process for a drone (restarted): back in the formation once armed.
      const auto inc = incarnation_.find(s.drone_id);
      if (inc != incarnation_.end() && inc->second != s.incarnation && s.incarnation != 0) {
        // The old process is gone: lost, whether or not its loss of
        // liveliness was seen (keep-last 1: the new process's first status
        // may replace it in the reader).
        Event(fmt::format("drone {}: a new process (restarted)", s.drone_id));
        DroneLost(s.drone_id);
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
        Event(fmt::format("drone {} is back (the same process, after a stall)", s.drone_id));
      }
      const auto prev =
          drone_state_.count(s.drone_id) ? drone_state_[s.drone_id] : shoal_DRONE_STARTING;
      drone_state_[s.drone_id] = s.state;
      // A restarted drone may go from RUNNING to RUNNING ("joined the run in
      // progress") with its intermediate states replaced in its writer's
      // history before this reader matched it: the detail tells.
      std::string& prev_detail = drone_detail_[s.drone_id];
      const bool detail_changed = prev_detail != s.detail;
      prev_detail = s.detail;
      if (s.state != prev || detail_changed) {
        Event(fmt::format("drone {}: {} ({})", s.drone_id, StateName(s.state), s.detail));
      }
      if (s.state == shoal_DRONE_FAILSAFE && failsafe_reported_.insert(s.drone_id).second) {
        metrics_.AddFailsafe();
      }
      // Done before the STOP (a signal to the drone alone): gone from the run.
      if (s.state == shoal_DRONE_DONE && prev != shoal_DRONE_DONE && started_ && !stop_sent_) {
        Event(fmt::format("drone {} left the run before its end ({})", s.drone_id, s.detail));
        DroneLost(s.drone_id);
      }
      MaybeArm(s);
    }
  }
  dds::SampleBuffer<shoal_PlantStatus, 8> ps;
  for (std::int32_t n; (n = pstatus_.TakeInto(ps)) > 0;) {
    for (std::int32_t i = 0; i < n; ++i) {
      const dds_sample_info_t& info = ps.info(i);
      if (!info.valid_data) {
        if (info.instance_state != DDS_ALIVE_INSTANCE_STATE && !plant_done_ &&
            !plant_interrupted_) {
          plant_detail_ = "the plant lost liveliness (process gone?)";
          Event(plant_detail_);
          if (started_) {
            // Gone, or stalled with the whole machine: wait a grace period
            // for it to speak again before the run ends.
            if (plant_lost_ns_ == 0) plant_lost_ns_ = WallNs();
          } else {
            plant_error_ = true;
          }
        }
        continue;
      }
      const shoal_PlantStatus& s = ps[i];
      if (plant_lost_ns_ != 0 && s.run_id == run_id_) {
        plant_lost_ns_ = 0;
        Event("the plant is back (it stalled)");
      }
      if (s.run_id != run_id_) {
        plant_seen_ = true;  // alive: idle, or busy with another run
        continue;
      }
      const bool changed =
          !plant_ || plant_->state != s.state || std::strcmp(plant_->detail, s.detail) != 0;
      plant_ = s;
      if (changed)
        Event(fmt::format("plant: state {} ({}), step {}, misses {}", static_cast<int>(s.state),
                          s.detail, s.step, s.misses));
      if (s.state == shoal_PLANT_DONE) plant_done_ = true;
      // A Ctrl-C reaches every process of a run at once: the plant may
      // report it before this process sees its own signal.
      if (s.state == shoal_PLANT_INTERRUPTED) plant_interrupted_ = true;
      if (s.state == shoal_PLANT_ERROR) {
        plant_error_ = true;
        plant_detail_ = s.detail;
      }
    }
  }
}

void SupervisorNode::DroneLost(int id) {
  if (std::find(lost_.begin(), lost_.end(), id) != lost_.end()) return;
  lost_.push_back(id);
  std::sort(lost_.begin(), lost_.end());
  degraded_ = true;
  const int next = ActiveLeader(scenario_.LeaderId(), scenario_.faults.leader_successors, lost_);
  if (id == leading_) {
    Event(next != 0
              ? fmt::format("the leader (drone {}) is lost: drone {} is its successor", id, next)
              : fmt::format("the leader (drone {}) is lost and no successor is left", id));
  }
  const std::vector<int> cut = CutOffFromReference(scenario_, lost_);
  if (!cut.empty()) {
    Event(fmt::format("drone(s) {} can no longer reach the reference (lost: {})",
                      fmt::join(cut, ", "), fmt::join(lost_, ", ")));
  } else {
    Event(fmt::format("the sensing graph still reaches every live drone (lost: {})",
                      fmt::join(lost_, ", ")));
  }
}

void SupervisorNode::MaybeArm(const shoal_DroneStatus& s) {
  if (s.state != shoal_DRONE_DISARMED || !s.ready_to_arm || s.run_id != run_id_) return;
  if (!scenario_.faults.rearm) return;
  auto& armed = armed_incarnation_[s.drone_id];
  if (armed == s.incarnation) return;
  armed = s.incarnation;
  shoal_ArmCommand a{};
  a.drone_id = s.drone_id;
  a.run_id = run_id_;
  a.incarnation = s.incarnation;
  a.stamp_ns =
      std::llround(static_cast<double>(last_truth_step_) * scenario_.ControlPeriod() * 1e9);
  a.armed = true;
  std::strncpy(a.reason, "fresh data after rejoining", sizeof(a.reason) - 1);
  const dds_return_t rc = arm_writers_[static_cast<size_t>(index_of_.at(s.drone_id))]->Write(a);
  if (rc < 0) {
    Event(fmt::format("drone {}: arm command failed: {}", s.drone_id, dds::RetcodeText(rc)));
    return;
  }
  Event(fmt::format("drone {}: armed after rejoining (fresh data)", s.drone_id));
}

void SupervisorNode::WriteRunControl(shoal_RunCommand command) {
  shoal_RunControl rc{};
  rc.run_id = run_id_;
  rc.command = command;
  rc.step = command == shoal_RUN_STOP ? last_truth_step_ : 0;
  const std::string path = std::filesystem::absolute(opt_.scenario_path).string();
  std::strncpy(rc.scenario_path, path.c_str(), sizeof(rc.scenario_path) - 1);
  rc.clock = scenario_.clock == ClockMode::kRealtime ? shoal_CLOCK_REALTIME : shoal_CLOCK_LOCKSTEP;
  rc.rate_factor = opt_.rate_factor;
  dds::Check(rc_.Write(rc), "RunControl");
}

bool SupervisorNode::WaitAttach() {
  Event(fmt::format("attach: looking for a run of {} in progress", opt_.scenario_path));
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opt_.ready_timeout_s);
  std::array<dds_attach_t, 8> fired{};
  dds::SampleBuffer<shoal_PlantStatus, 8> ps;
  while (!stop_) {
    for (std::int32_t n; (n = pstatus_.TakeInto(ps)) > 0;) {
      for (std::int32_t i = 0; i < n; ++i) {
        if (!ps.info(i).valid_data || ps[i].state != shoal_PLANT_RUNNING) continue;
        run_id_ = ps[i].run_id;
        attached_at_step_ = ps[i].step;
        plant_ = ps[i];
        // The run's clock, as the plant runs it (not this command line's).
        scenario_.clock = ps[i].realtime ? ClockMode::kRealtime : ClockMode::kLockstep;
        if (ps[i].realtime && ps[i].rate_factor > 0.0) opt_.rate_factor = ps[i].rate_factor;
      }
    }
    if (plant_) {
      Event(fmt::format("attach: run {:#x} at step {}", run_id_, attached_at_step_));
      WriteRunControl(shoal_RUN_START);  // late joiners find the run again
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
  shoal_RunControl rc{};
  rc.run_id = run_id_;
  rc.command = shoal_RUN_CONFIGURE;
  const std::string path = std::filesystem::absolute(opt_.scenario_path).string();
  std::strncpy(rc.scenario_path, path.c_str(), sizeof(rc.scenario_path) - 1);
  rc.clock = scenario_.clock == ClockMode::kRealtime ? shoal_CLOCK_REALTIME : shoal_CLOCK_LOCKSTEP;
  rc.rate_factor = opt_.rate_factor;
  dds::Check(rc_.Write(rc), "RunControl CONFIGURE");
  Event(fmt::format(
      "run {:#x}: configure {} ({} drones, {} clock{})", run_id_, path, scenario_.vehicles.size(),
      scenario_.clock == ClockMode::kLockstep ? "lockstep" : "realtime",
      scenario_.clock == ClockMode::kRealtime ? fmt::format(" x{}", opt_.rate_factor) : ""));
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opt_.ready_timeout_s);
  std::array<dds_attach_t, 8> fired{};
  while (!stop_) {
    TakeStatus();
    if (plant_error_) {
      not_ready_ = "plant failed to configure: " + plant_detail_;
      Event(not_ready_);
      return false;
    }
    for (const auto& [id, st] : drone_state_) {
      if (st == shoal_DRONE_FAILSAFE) {
        not_ready_ = fmt::format("drone {} failed to configure", id);
        Event(not_ready_);
        return false;
      }
    }
    std::vector<std::string> absent, configuring;
    if (plant_ && plant_->state == shoal_PLANT_READY) {
      // ready
    } else if (plant_ || plant_seen_) {
      configuring.push_back("plant");
    } else {
      absent.push_back("plant");
    }
    for (const VehicleSpec& v : scenario_.vehicles) {
      auto it = drone_state_.find(v.id);
      if (it != drone_state_.end() && it->second == shoal_DRONE_READY) continue;
      if (it != drone_state_.end() || busy_.count(v.id)) {
        configuring.push_back(fmt::format("drone {}", v.id));
      } else {
        absent.push_back(fmt::format("drone {}", v.id));
      }
    }
    // Our readers must have matched every writer before START, or the first
    // (volatile) samples could be dropped on our side.
    const int n = static_cast<int>(scenario_.vehicles.size());
    if (absent.empty() && configuring.empty() && tel_.MatchedWriters() >= n &&
        truth_.MatchedWriters() >= 1) {
      return true;
    }
    if (absent.empty() && configuring.empty())
      configuring.push_back("(telemetry readers matching)");
    if (std::chrono::steady_clock::now() > deadline) {
      std::vector<std::string> parts;
      if (!absent.empty())
        parts.push_back(fmt::format("{} never appeared", fmt::join(absent, ", ")));
      if (!configuring.empty()) {
        parts.push_back(fmt::format("{} not ready for this run (configuring, or busy with another)",
                                    fmt::join(configuring, ", ")));
      }
      not_ready_ =
          fmt::format("not ready after {} s: {}", opt_.ready_timeout_s, fmt::join(parts, "; "));
      Event(not_ready_);
      return false;
    }
    waitset_.Wait(std::chrono::milliseconds(100), fired);
  }
  return false;
}

void SupervisorNode::TakeTruth() {
  dds::Sample<shoal_GroundTruth> g;
  while (truth_.TakeOne(g) > 0) {
    if (g->run_id != run_id_) continue;
    const std::uint32_t n = g->vehicles._length;
    if (n != scenario_.vehicles.size()) {
      ++truth_gaps_;
      continue;
    }
    join_.Truth(g->step, WallNs());
    if (g->step < next_emit_) continue;  // too late, already written
    StepRecord& r = At(g->step);
    r.has_truth = true;
    dds::FromIdl(*g, r.truth);
    any_truth_ = true;
    last_truth_step_ = std::max(last_truth_step_, static_cast<std::uint64_t>(g->step));
    last_truth_wall_ns_ = WallNs();
  }
}

bool SupervisorNode::FromItsDrone(dds::DroneSenders& senders, const dds_sample_info_t& info,
                                  std::int32_t drone_id, const char* what) {
  const int sender = senders.DroneOf(info.publication_handle);
  if (sender == drone_id) return true;
  if (rejects_.Note(dds::Reject::kSender)) {
    Event(fmt::format("{} for drone {} written in {} rejected", what, drone_id,
                      dds::SenderText(sender)));
  }
  return false;
}

void SupervisorNode::TakeTelemetry() {
  tel_senders_.Poll();
  dds::Sample<shoal_DroneTelemetry> t;
  while (tel_.TakeOne(t) > 0) {
    if (!FromItsDrone(tel_senders_, t.info(), t->drone_id, "telemetry")) continue;
    if (t->run_id != run_id_) continue;  // another run's (a writer's history): not ours to count
    if (const auto why = dds::CheckTelemetry(*t)) {
      if (rejects_.Note(*why)) {
        Event(fmt::format("telemetry of drone {} step {} rejected: {}", t->drone_id, t->step,
                          dds::RejectName(*why)));
      }
      continue;
    }
    auto it = index_of_.find(t->drone_id);
    if (it == index_of_.end()) {
      if (rejects_.Note(dds::Reject::kUnknownId))
        Event(fmt::format("telemetry from unknown drone id {} ignored", t->drone_id));
      continue;
    }
    dds::FromIdl(*t, scenario_.ControlPeriod(), report_);
    InputCounts& counts = inputs_[static_cast<size_t>(it->second)];
    counts.measurements = std::max(counts.measurements, report_.measurements);
    counts.foreign = std::max(counts.foreign, report_.foreign_measurements);
    counts.rejected = std::max(counts.rejected, report_.rejected_samples);
    join_.Telemetry(static_cast<std::size_t>(it->second), t->step, WallNs());
    if (t->step < next_emit_) continue;
    StepRecord& r = At(t->step);
    TelemetryRow row;
    row.step = report_.step;
    row.t_s = report_.t_s;
    row.id = t->drone_id;
    row.out = report_.out;
    r.rows[it->second] = row;
  }
}

void SupervisorNode::Emit(std::uint64_t step, StepRecord& r) {
  const double t = static_cast<double>(step) * scenario_.ControlPeriod();
  for (size_t i = 0; i < r.rows.size(); ++i) {
    DroneSample& d = samples_[i];
    d.id = scenario_.vehicles[i].id;
    const dds::TruthRecord& truth = r.truth[i];
    d.eta = truth.state.eta;
    d.nu = truth.state.nu;
    d.z = truth.state.z;
    d.valid = r.rows[i].has_value();
    if (!d.valid) {
      ++telemetry_gaps_;
      csv_->Write(TruthOnlyRow(step, t, d.id, truth.state, truth.tau_applied, truth.tau_applied_z));
      continue;
    }
    TelemetryRow& row = *r.rows[i];
    row.truth = truth.state;
    row.tau_applied = truth.tau_applied;
    row.tau_applied_z = truth.tau_applied_z;
    csv_->Write(row);
    d.tau_cmd = row.out.tau;
    d.tau_applied = row.tau_applied;
    d.e_psi = row.out.terms.e[2];
    d.c = row.out.terms.c;
    d.w_norm = row.out.terms.w_norm;
    d.s = row.out.terms.s;
    d.formation_scale = row.out.formation_scale;
    d.detour_active = row.out.detour_active;
    // Who leads, from the telemetry (reliable, deep): a successor's rows
    // carry the successor bit while it leads.
    const bool successor_leads = (row.out.mode & kModeSuccessor) != 0;
    if (successor_leads && leading_ != d.id) {
      Event(fmt::format("hand-over: drone {} leads in place of drone {}", d.id, leading_));
      leading_ = d.id;
      ++handovers_;
      degraded_ = true;
    } else if (!successor_leads && leading_ == d.id && static_cast<int>(i) != leader_index_) {
      leading_ = scenario_.LeaderId();
      Event(fmt::format("hand-over: drone {} leads again in place of drone {}", leading_, d.id));
      ++handovers_;
    }
    if (static_cast<int>(i) == leader_index_) {
      if (row.out.detour_active != leader_detour_) {
        Event(row.out.detour_active ? "leader: obstacle detour begins" : "leader: detour ends");
      }
      if ((row.out.formation_scale < 1.0) != (leader_scale_ < 1.0)) {
        Event(row.out.formation_scale < 1.0 ? "formation: shrinking for a passage"
                                            : "formation: back to full size");
      }
      leader_detour_ = row.out.detour_active;
      leader_scale_ = row.out.formation_scale;
      leader_mode_ = row.out.mode;
    }
  }
  metrics_.Add(t, samples_);
}

bool SupervisorNode::Waiting(std::uint64_t step, const StepRecord& r) const {
  const std::int64_t now = WallNs();
  if (!r.has_truth && join_.ExpectTruth(step, now)) return true;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    if (r.rows[i]) continue;
    const int id = scenario_.vehicles[i].id;
    const bool lost = std::find(lost_.begin(), lost_.end(), id) != lost_.end();
    if (join_.ExpectRow(i, step, lost, now)) return true;
  }
  return false;
}

void SupervisorNode::Flush(bool all) {
  while (!pending_.empty()) {
    auto it = pending_.begin();
    StepRecord& r = it->second;
    if (!all && Waiting(it->first, r)) break;
    // Steps of which nothing at all arrived (a recorder starved past the
    // readers' history): counted and told, never silently skipped. An
    // attached supervisor starts where the run is.
    if (any_emitted_ && it->first > next_emit_) {
      truth_gaps_ += static_cast<long>(it->first - next_emit_);
      Event(fmt::format("steps {}-{}: neither truth nor telemetry arrived (not recorded)",
                        next_emit_, it->first - 1));
    }
    any_emitted_ = true;
    if (r.has_truth) {
      Emit(it->first, r);
    } else {
      ++truth_gaps_;
    }
    next_emit_ = it->first + 1;
    pending_.erase(it);
  }
  ReportRecorded(false);
}

void SupervisorNode::ReportRecorded(bool now) {
  if (!now &&
      (!any_emitted_ || (reported_any_ && next_emit_ < reported_steps_ + kReportEverySteps)))
    return;
  shoal_RecorderStatus s{};
  s.run_id = run_id_;
  s.recorded_steps = next_emit_;
  const dds_return_t rc = recorder_.Write(s);
  if (rc < 0) spdlog::warn("RecorderStatus write failed: {}", dds::RetcodeText(rc));
  reported_steps_ = next_emit_;
  reported_any_ = true;
}

void SupervisorNode::Progress(bool final_line) {
  const double t = static_cast<double>(last_truth_step_) * scenario_.ControlPeriod();
  const char* phase = leader_detour_        ? "obstacle detour"
                      : leader_scale_ < 1.0 ? "narrow passage"
                                            : "formation tracking";
  const std::string line =
      fmt::format("t = {:6.1f} / {:.0f} s | {} | closest pair so far {:.2f} m | misses {}", t,
                  scenario_.duration_s, phase,
                  metrics_.min_pair_distance() < 1e299 ? metrics_.min_pair_distance() : 0.0,
                  plant_ ? plant_->misses : 0);
  if (isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "\r%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

int SupervisorNode::Finish(int code, const std::string& reason) {
  stop_sent_ = true;
  WriteRunControl(shoal_RUN_STOP);
  Flush(true);
  csv_->Flush();
  const double wall = static_cast<double>(WallNs() - wall_start_ns_) * 1e-9;
  if (plant_) {  // the plant counts the misses and times the loop
    metrics_.AddMiss(plant_->misses);
    if (plant_->latency_samples > 0) {
      metrics_.SetLatency(plant_->latency_p50_us, plant_->latency_p99_us, plant_->latency_max_us,
                          static_cast<long>(plant_->latency_samples));
    }
  }
  nlohmann::json s = metrics_.Summary(wall);
  s["mode"] = "distributed";
  s["run_id"] = fmt::format("{:#x}", run_id_);
  s["domain"] = opt_.domain;
  s["telemetry_gaps"] = telemetry_gaps_;
  s["truth_gaps"] = truth_gaps_;
  std::uint64_t used = 0;
  for (auto& d : s["drones"]) {
    const InputCounts& counts = inputs_[static_cast<size_t>(index_of_.at(d["id"].get<int>()))];
    d["measurements"] = counts.measurements;
    d["foreign_measurements"] = counts.foreign;
    d["rejected_samples"] = counts.rejected;
    used += counts.measurements;
  }
  // What the transport delivered, as the application saw it: measurements a
  // drone acted on, and commands that reached the plant in time for their step.
  const auto steps = s["steps"].get<std::uint64_t>();
  const double expected =
      static_cast<double>(steps) * static_cast<double>(scenario_.vehicles.size());
  if (expected > 0 && plant_) {
    s["delivery"] = {{"measurements_used_fraction", static_cast<double>(used) / expected},
                     {"commands_in_time_fraction",
                      std::max(0.0, 1.0 - static_cast<double>(plant_->misses) / expected)}};
  } else {
    s["delivery"] = nullptr;
  }
  s["rejected_by_reason"] = {{"supervisor", rejects_.Text()}};
  s["rejected_samples"] = {{"supervisor", rejects_.total()},
                           {"plant", plant_ ? plant_->rejected_samples : 0}};
  if (plant_) {
    s["lost_drones"] = plant_->lost_drones;
    if (plant_->latency_samples > 0) {
      s["step_start_lateness_us"] = {{"p99", plant_->start_lateness_p99_us},
                                     {"max", plant_->start_lateness_max_us}};
      s["late_commands"] = plant_->late_commands;
    }
  }
  if (scenario_.clock == ClockMode::kRealtime) s["rate_factor"] = opt_.rate_factor;
  // Faults: what was lost, who led, what came back, and every event.
  nlohmann::json lost = nlohmann::json::array();
  for (int id : lost_) lost.push_back(id);
  s["faults"] = {
      {"lost_drones", lost}, {"handovers", handovers_},
      {"rejoins", rejoins_}, {"returns", returns_},
      {"leader", leading_},  {"cut_off_from_reference", CutOffFromReference(scenario_, lost_)}};
  nlohmann::json fragile = nlohmann::json::array();
  for (const SinglePointOfFailure& w : SinglePointsOfFailure(scenario_))
    fragile.push_back({{"lost", w.lost}, {"cut_off", w.cut_off}});
  s["faults"]["single_points_of_failure"] = fragile;
  if (opt_.attach) s["attached_at_step"] = attached_at_step_;
  nlohmann::json events = nlohmann::json::array();
  for (const EventRecord& e : event_log_)
    events.push_back({{"t_s", e.t_s}, {"wall_s", e.wall_s}, {"what", e.what}});
  s["events"] = events;
  // The plant's count: drones it lost that this supervisor did not see go
  // (they left before it attached, or came back before it noticed).
  if (plant_ && plant_->drones_ever_lost > 0) degraded_ = true;
  VerdictInput in;
  in.code = code;
  in.reason = reason;
  in.degraded = degraded_;
  in.rejoins = rejoins_;
  in.returns = returns_;
  in.handovers = handovers_;
  in.leading = leading_;
  in.lost = lost_;
  in.cut_off = CutOffFromReference(scenario_, lost_);
  in.collisions = s["collisions"].get<int>();
  in.below_d_in = metrics_.below_d_in_reason();
  in.unstable = metrics_.unstable();
  in.unstable_t_s = metrics_.unstable_time();
  in.lockstep = scenario_.clock == ClockMode::kLockstep;
  in.misses = s["misses"].get<long>();
  if (s["delivery"].is_object())
    in.commands_in_time = s["delivery"]["commands_in_time_fraction"].get<double>();
  in.failsafes = s["failsafes"].get<int>();
  in.truth_gaps = truth_gaps_;
  in.telemetry_gaps = telemetry_gaps_;
  const Verdict verdict = JudgeRun(in);
  const int final_code = verdict.code;
  const std::string& final_reason = verdict.reason;
  s["result"] = verdict.result;
  s["reason"] = verdict.reason;
  s["failed_by"] = verdict.failed_by;
  WriteJson(s, out_dir_ + "/summary.json");
  Event(fmt::format("run end: {} ({})", s["result"].get<std::string>(), final_reason));

  if (!opt_.plot_script.empty() && any_truth_) {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' >> '{}/events.log' 2>&1",
                                        opt_.plot_script, out_dir_, out_dir_);
    events_.close();
    const int rc_plot = std::system(cmd.c_str());
    events_.open(out_dir_ + "/events.log", std::ios::app);
    if (rc_plot != 0) Event(fmt::format("figures: plot script failed (status {})", rc_plot));
  }
  std::printf("%s\n", s.dump(2).c_str());
  std::printf("run folder: %s\n", std::filesystem::absolute(out_dir_).string().c_str());
  std::fflush(stdout);
  return final_code;
}

int SupervisorNode::Run() {
  wall_start_ns_ = WallNs();
  // A valid but fragile sensing graph: say who would be cut off by one loss.
  for (const SinglePointOfFailure& w : SinglePointsOfFailure(scenario_)) {
    Event(fmt::format(
        "graph: losing drone {} would cut drone(s) {} off from the reference{}", w.lost,
        fmt::join(w.cut_off, ", "),
        w.lost == scenario_.LeaderId() ? " (faults.leader_successors can take over)" : ""));
  }
  if (opt_.attach) {
    if (!WaitAttach()) return Finish(stop_ ? 130 : 3, stop_ ? "interrupted" : not_ready_);
    Event("recording");
  } else {
    if (!WaitReady()) return Finish(stop_ ? 130 : 3, stop_ ? "interrupted" : not_ready_);
    ReportRecorded(true);  // recording from step 0: the plant keeps within reach of it
    WriteRunControl(shoal_RUN_START);
    Event("start");
  }
  started_ = true;
  join_.Start(WallNs());
  wall_start_ns_ = WallNs();
  last_truth_wall_ns_ = WallNs();
  std::int64_t last_progress = WallNs();
  std::array<dds_attach_t, 8> fired{};
  const double progress_period_s = isatty(STDERR_FILENO) ? 0.5 : 5.0;
  while (!stop_) {
    waitset_.Wait(std::chrono::milliseconds(100), fired);
    TakeTruth();
    TakeTelemetry();
    TakeStatus();
    Flush(false);
    if (opt_.progress && static_cast<double>(WallNs() - last_progress) * 1e-9 > progress_period_s) {
      last_progress = WallNs();
      Progress(false);
    }
    if (plant_lost_ns_ != 0) {
      if (last_truth_wall_ns_ > plant_lost_ns_) {
        plant_lost_ns_ = 0;
        Event("the plant is back (it stalled)");
      } else if (WallNs() - plant_lost_ns_ > kPlantLossGraceNs) {
        plant_error_ = true;  // plant_detail_ says why
      }
    }
    if (plant_error_ || plant_interrupted_ || !metrics_.divergence().empty()) break;
    if (plant_done_) {
      // Everything the plant wrote is on its way: drain until the last step
      // is complete or a short grace period passed.
      const std::uint64_t last = plant_->step > 0 ? plant_->step - 1 : 0;
      const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (next_emit_ <= last && std::chrono::steady_clock::now() < grace && !stop_) {
        waitset_.Wait(std::chrono::milliseconds(50), fired);
        TakeTruth();
        TakeTelemetry();
        Flush(false);
      }
      break;
    }
    if (static_cast<double>(WallNs() - last_truth_wall_ns_) * 1e-9 > opt_.stall_timeout_s) {
      Event(fmt::format("no ground truth for {} s: the plant stalled", opt_.stall_timeout_s));
      plant_error_ = true;
      plant_detail_ = "stalled";
      break;
    }
  }
  if (opt_.progress) Progress(true);
  if (stop_) return Finish(130, "interrupted by a signal");
  if (plant_interrupted_) return Finish(130, "interrupted: the plant was stopped by a signal");
  if (!metrics_.divergence().empty()) {
    Event("diverged: " + metrics_.divergence());
    return Finish(3, fmt::format("diverged at {:.2f} s: {}", metrics_.divergence_time(),
                                 metrics_.divergence()));
  }
  if (plant_error_) {
    // The drones react to a lost plant within the same lease: record their
    // failsafe states before the run ends (at most one second).
    const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() < grace && !stop_) {
      TakeStatus();
      const bool all_safe = std::all_of(
          scenario_.vehicles.begin(), scenario_.vehicles.end(), [&](const VehicleSpec& v) {
            auto it = drone_state_.find(v.id);
            return it != drone_state_.end() && it->second == shoal_DRONE_FAILSAFE;
          });
      if (all_safe) break;
      waitset_.Wait(std::chrono::milliseconds(50), fired);
    }
    return Finish(3, "plant error: " + plant_detail_);
  }
  return Finish(0, "completed");
}

}  // namespace shoal::app
