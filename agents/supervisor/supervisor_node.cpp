// SPDX-License-Identifier: Apache-2.0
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
      out_dir_(o.out_dir),
      metrics_(scenario_),
      fleet_(scenario_, run_id_, [this](const std::string& what) { Event(what); }),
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
      recorder_status_(participant_, t_recorder_),
      waitset_(participant_),
      truth_cond_(truth_),
      tel_cond_(tel_),
      dstatus_cond_(dstatus_),
      pstatus_cond_(pstatus_),
      t_arm_(participant_, dds::QosOptions{o.liveliness_lease, dds::kDefaultRecordingDepth}) {
  created_ns_ = WallNs();
  const std::string path = std::filesystem::absolute(opt_.scenario_path).string();
  constexpr std::size_t kMaxPath = sizeof(shoal_RunControl::scenario_path) - 1;
  if (path.size() > kMaxPath) {
    throw std::runtime_error(
        fmt::format("the scenario path is {} characters long, over the {} "
                    "that RunControl carries: '{}'",
                    path.size(), kMaxPath, path));
  }
  for (size_t k = 0; k < scenario_.vehicles.size(); ++k) {
    const VehicleSpec& v = scenario_.vehicles[k];
    index_of_[v.id] = static_cast<int>(k);
    arm_pubs_.push_back(std::make_unique<dds::Publisher>(
        participant_, std::vector<std::string>{dds::DronePartition(v.id)}));
    arm_writers_.push_back(
        std::make_unique<dds::Writer<shoal_ArmCommand>>(*arm_pubs_.back(), t_arm_));
  }
  inputs_.resize(scenario_.vehicles.size());
  waitset_.Attach(truth_cond_, kTruth);
  waitset_.Attach(tel_cond_, kTel);
  waitset_.Attach(dstatus_cond_, kDroneStatus);
  waitset_.Attach(pstatus_cond_, kPlantStatus);

  std::filesystem::create_directories(out_dir_);
  events_.open(out_dir_ + "/events.log");
  if (!events_) throw std::runtime_error("cannot write '" + out_dir_ + "/events.log'");
  recorder_ =
      std::make_unique<RunRecorder>(scenario_, out_dir_ + "/telemetry.csv", kJoinWaitNs, metrics_,
                                    fleet_, [this](const std::string& what) { Event(what); });
  WriteScene(scenario_, out_dir_ + "/scene.json");
}

void SupervisorNode::Wake() {
  stop_ = true;
  waitset_.Wake();
}

double SupervisorNode::RunTime() const {
  return recorder_ && recorder_->any_truth()
             ? static_cast<double>(recorder_->last_truth_step()) * scenario_.ControlPeriod()
             : 0.0;
}

void SupervisorNode::Event(const std::string& what) {
  const double t = RunTime();
  events_ << fmt::format("{:10.3f} {}\n", t, what);
  events_.flush();
  if (event_log_.size() < 1000) {
    event_log_.push_back({t, static_cast<double>(WallNs() - created_ns_) * 1e-9, what});
  }
  spdlog::info("{}", what);
}

void SupervisorNode::TakeStatus() {
  TakeDroneStatus();
  TakePlantStatus();
}

void SupervisorNode::TakeDroneStatus() {
  dstatus_senders_.Poll();
  dds::SampleBuffer<shoal_DroneStatus, 16> ds;
  for (std::int32_t n; (n = dstatus_.TakeInto(ds)) > 0;) {
    for (std::int32_t i = 0; i < n; ++i) {
      const shoal_DroneStatus& s = ds[i];
      const dds_sample_info_t& info = ds.info(i);
      if (!info.valid_data) {
        // No writer left (its liveliness lost: Cyclone disposes or leaves the
        // instance without writers). Only the drone's own writer may end its
        // instance (a dispose from another drone's partition is rejected).
        if (info.instance_state != DDS_ALIVE_INSTANCE_STATE && index_of_.count(s.drone_id) &&
            FromItsDrone(dstatus_senders_, info, s.drone_id, "end of a status instance")) {
          fleet_.OnGone(s.drone_id);
        }
        continue;
      }
      if (!FromItsDrone(dstatus_senders_, info, s.drone_id, "status")) continue;
      if (!index_of_.count(s.drone_id)) {
        if (rejects_.Note(dds::Reject::kUnknownId))
          Event(fmt::format("status from unknown drone id {} ignored", s.drone_id));
        continue;
      }
      if (dds::FromIdl(s, drone_status_) != dds::ConvertStatus::kOk) {
        if (rejects_.Note(dds::Reject::kOutOfRange))
          Event(fmt::format("status of drone {} rejected: state {} is not a drone state",
                            s.drone_id, static_cast<long long>(s.state)));
        continue;
      }
      const FleetMonitor::Outcome o = fleet_.OnStatus(drone_status_, RunTime());
      if (o.new_failsafe) metrics_.AddFailsafe();
      if (o.arm) SendArm(*o.arm);
    }
  }
}

void SupervisorNode::TakePlantStatus() {
  dds::SampleBuffer<shoal_PlantStatus, 8> ps;
  PlantStatusReport r;
  for (std::int32_t n; (n = pstatus_.TakeInto(ps)) > 0;) {
    for (std::int32_t i = 0; i < n; ++i) {
      const dds_sample_info_t& info = ps.info(i);
      if (!info.valid_data) {
        if (info.instance_state != DDS_ALIVE_INSTANCE_STATE && !plant_.done &&
            !plant_.interrupted) {
          plant_.detail = "the plant lost liveliness (process gone?)";
          Event(plant_.detail);
          if (started_) {
            // Gone, or stalled with the whole machine: wait a grace period
            // for it to speak again before the run ends.
            if (plant_.lost_ns == 0) plant_.lost_ns = WallNs();
          } else {
            plant_.error = true;
          }
        }
        continue;
      }
      if (dds::FromIdl(ps[i], r) != dds::ConvertStatus::kOk) {
        if (rejects_.Note(dds::Reject::kOutOfRange))
          Event(fmt::format("plant status rejected: state {} is not a plant state",
                            static_cast<long long>(ps[i].state)));
        continue;
      }
      OnPlantStatus(r);
    }
  }
}

void SupervisorNode::OnPlantStatus(const PlantStatusReport& s) {
  if (plant_.lost_ns != 0 && s.run_id == run_id_) {
    plant_.lost_ns = 0;
    Event("the plant is back (it stalled)");
  }
  if (s.run_id != run_id_) {
    plant_.seen = true;  // alive: idle, or busy with another run
    return;
  }
  const bool changed =
      !plant_.status || plant_.status->state != s.state || plant_.status->detail != s.detail;
  plant_.status = s;
  if (changed)
    Event(fmt::format("plant: state {} ({}), step {}, misses {}", static_cast<int>(s.state),
                      s.detail, s.step, s.misses));
  if (s.state == PlantState::kDone) plant_.done = true;
  // A Ctrl-C reaches every process of a run at once: the plant may report it
  // before this process sees its own signal.
  if (s.state == PlantState::kInterrupted) plant_.interrupted = true;
  if (s.state == PlantState::kError) {
    plant_.error = true;
    plant_.detail = s.detail;
  }
}

void SupervisorNode::SendArm(const ArmOrder& a) {
  shoal_ArmCommand wire{};
  dds::ToIdl(a, wire);
  const dds_return_t rc = arm_writers_[static_cast<size_t>(index_of_.at(a.drone_id))]->Write(wire);
  if (rc < 0) {
    Event(fmt::format("drone {}: arm command failed: {}", a.drone_id, dds::RetcodeText(rc)));
    return;
  }
  Event(fmt::format("drone {}: armed after rejoining (fresh data)", a.drone_id));
}

void SupervisorNode::WriteRunControl(RunCommand command) {
  RunOrder o;
  o.run_id = run_id_;
  o.command = command;
  o.step = command == RunCommand::kStop ? recorder_->last_truth_step() : 0;
  o.scenario_path = std::filesystem::absolute(opt_.scenario_path).string();
  o.clock = scenario_.clock;
  o.rate_factor = opt_.rate_factor;
  shoal_RunControl rc{};
  dds::ToIdl(o, rc);  // the path's length was checked at construction
  dds::Check(rc_.Write(rc), "RunControl");
}

void SupervisorNode::TakeTruth() {
  dds::Sample<shoal_GroundTruth> g;
  while (truth_.TakeOne(g) > 0) {
    if (g->run_id != run_id_) continue;
    if (g->vehicles._length != scenario_.vehicles.size()) {
      recorder_->BadTruth();
      continue;
    }
    dds::FromIdl(*g, truth_scratch_);
    recorder_->Truth(g->step, truth_scratch_, WallNs());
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
    recorder_->Row(static_cast<std::size_t>(it->second), t->drone_id, report_, WallNs());
  }
}

void SupervisorNode::Flush(bool all) {
  recorder_->Flush(all, WallNs());
  ReportRecorded(false);
}

void SupervisorNode::ReportRecorded(bool now) {
  const std::uint64_t next = recorder_->next_step();
  if (!now &&
      (!recorder_->any_written() || (reported_any_ && next < reported_steps_ + kReportEverySteps)))
    return;
  shoal_RecorderStatus s{};
  dds::ToIdl(RecorderProgress{run_id_, next}, s);
  const dds_return_t rc = recorder_status_.Write(s);
  if (rc < 0) spdlog::warn("RecorderStatus write failed: {}", dds::RetcodeText(rc));
  reported_steps_ = next;
  reported_any_ = true;
}

void SupervisorNode::Progress(bool final_line) {
  const char* phase = recorder_->leader_detour()        ? "obstacle detour"
                      : recorder_->leader_scale() < 1.0 ? "narrow passage"
                                                        : "formation tracking";
  const std::string line =
      fmt::format("t = {:6.1f} / {:.0f} s | {} | closest pair so far {:.2f} m | misses {}",
                  RunTime(), scenario_.duration_s, phase,
                  metrics_.min_pair_distance() < 1e299 ? metrics_.min_pair_distance() : 0.0,
                  plant_.status ? plant_.status->misses : 0);
  if (isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "\r%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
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
    StartMcap();
    Event("recording");
  } else {
    StartMcap();
    if (!WaitReady()) return Finish(stop_ ? 130 : 3, stop_ ? "interrupted" : not_ready_);
    ReportRecorded(true);  // recording from step 0: the plant keeps within reach of it
    WriteRunControl(RunCommand::kStart);
    Event("start");
  }
  started_ = true;
  fleet_.Started();
  recorder_->Start(WallNs());
  wall_start_ns_ = WallNs();
  return Record();
}

int SupervisorNode::Record() {
  const std::int64_t start = WallNs();
  std::int64_t last_progress = start;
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
    const std::int64_t heard = std::max(start, recorder_->last_truth_wall_ns());
    if (plant_.lost_ns != 0) {
      if (heard > plant_.lost_ns) {
        plant_.lost_ns = 0;
        Event("the plant is back (it stalled)");
      } else if (WallNs() - plant_.lost_ns > kPlantLossGraceNs) {
        plant_.error = true;  // plant_.detail says why
      }
    }
    if (plant_.interrupted) {
      // The drones' telemetry of the plant's last steps is still on its way.
      if (recorder_->any_truth()) Drain(recorder_->last_truth_step());
      break;
    }
    if (plant_.error || !metrics_.divergence().empty()) break;
    if (plant_.done) {
      Drain(plant_.status->step > 0 ? plant_.status->step - 1 : 0);
      break;
    }
    if (static_cast<double>(WallNs() - heard) * 1e-9 > opt_.stall_timeout_s) {
      Event(fmt::format("no ground truth for {} s: the plant stalled", opt_.stall_timeout_s));
      plant_.error = true;
      plant_.detail = "stalled";
      break;
    }
  }
  if (opt_.progress) Progress(true);
  if (stop_) return Finish(130, "interrupted by a signal");
  if (plant_.interrupted) return Finish(130, "interrupted: the plant was stopped by a signal");
  if (!metrics_.divergence().empty()) {
    Event("diverged: " + metrics_.divergence());
    return Finish(3, fmt::format("diverged at {:.2f} s: {}", metrics_.divergence_time(),
                                 metrics_.divergence()));
  }
  if (plant_.error) {
    AwaitFailsafes();
    return Finish(3, "plant error: " + plant_.detail);
  }
  return Finish(0, "completed");
}

void SupervisorNode::Drain(std::uint64_t last) {
  // Everything the plant wrote is on its way: drain until step `last` is
  // complete or a short grace period passed.
  const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::array<dds_attach_t, 8> fired{};
  while (recorder_->next_step() <= last && std::chrono::steady_clock::now() < grace && !stop_) {
    waitset_.Wait(std::chrono::milliseconds(50), fired);
    TakeTruth();
    TakeTelemetry();
    Flush(false);
  }
}

void SupervisorNode::AwaitFailsafes() {
  const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::array<dds_attach_t, 8> fired{};
  while (std::chrono::steady_clock::now() < grace && !stop_) {
    TakeStatus();
    if (fleet_.AllIn(DroneState::kFailsafe)) break;
    waitset_.Wait(std::chrono::milliseconds(50), fired);
  }
}

}  // namespace shoal::app
