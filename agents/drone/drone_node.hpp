// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shell of shoal-drone: DDS in and out around the on-board controller.
// Reads only its own Measurement (partition "drone/<id>") and the run
// control; writes its ThrustCommand, AcousticOut, DroneTelemetry and
// DroneStatus. All control logic lives in common/control.

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "control/onboard_controller.hpp"
#include "dds/adapters.hpp"
#include "dds/rejects.hpp"
#include "dds/shoal_dds.hpp"
#include "dds/status_adapters.hpp"
#include "scenario/scenario.hpp"

namespace shoal::app {

struct DroneOptions {
  int id = 0;
  dds_domainid_t domain = 0;
  std::optional<dds::SecurityFiles> security;  ///< DDS Security (checked), or none
  dds_duration_t liveliness_lease = shoal::dds::kDefaultLivelinessLease;
  double match_timeout_s = 20.0;  ///< wait for the plant and the supervisor to match
  /// While running, no Measurement for this long (wall clock) means the plant
  /// or the run is gone: zero thrust, FAILSAFE, exit 1.
  double idle_timeout_s = 60.0;
};

class DroneNode {
 public:
  /// Creates every DDS entity; throws dds::Error on failure.
  explicit DroneNode(const DroneOptions& options);
  DroneNode(const DroneNode&) = delete;
  DroneNode& operator=(const DroneNode&) = delete;

  /// Runs until RunControl STOP for its run (exit 0), Wake() (exit 130), or a
  /// fatal error or no measurement for idle_timeout_s while running (exit 1).
  /// A CONFIGURE for another run while running is ignored: one run at a time.
  /// A START for a run it was not configured for (the process was restarted,
  /// or started late) makes it join that run in progress, disarmed: zero
  /// thrust until it has fresh data and the supervisor arms it.
  ///
  /// Failsafes (docs/faults.md): own-state data older than
  /// faults.stale_after_periods -> STALE, zero thrust, until fresh data; the
  /// plant's writer losing liveliness -> FAILSAFE, zero thrust, until it is
  /// back or the run stops; the supervisor's -> the leader holds the
  /// reference when faults.on_supervisor_loss is hold.
  int Run();
  /// Thread-safe: makes Run return.
  void Wake();

 private:
  void OnRunControl(const RunOrder& rc);
  /// Loads the run's scenario and waits until the plant and the supervisor
  /// match; on failure reports FAILSAFE and returns false.
  bool Configure(const RunOrder& rc);
  /// Whether the sample was this run's and this drone's (and was acted on).
  bool OnMeasurement(const shoal_Measurement& m);
  /// Whether the sample may reach the controller: this run's, this drone's,
  /// well formed (converted into m_); a refused one is counted and logged.
  /// Its first sample also starts the run if START is still in flight.
  bool Accept(const shoal_Measurement& wire);
  /// Flight state after the controller's step: a fresh sample ends STALE and
  /// a plant stall's FAILSAFE; a disarmed drone counts how long its data has
  /// been fresh and arms once that is enough and the supervisor asked.
  void UpdateFlightState(std::uint64_t step);
  /// A successor that took over the lead says so once, in its status.
  void NoteSuccession(std::uint64_t step);
  /// The step's answer: the acoustic message, the command (zero thrust
  /// unless armed, fresh and running) and the telemetry.
  void Answer(std::uint64_t step, std::int64_t measurement_stamp_ns);
  void OnArm(const ArmOrder& a);
  /// Takes the run control and the arm decisions (converted; bad ones logged).
  void TakeControl();
  /// Zero thrust for the last step (valid = false: the plant applies it at once).
  void CommandZero();
  /// The state while flying: RUNNING, or the failsafe/disarmed state in force.
  void SetFlightState(DroneState state, const std::string& detail);
  /// Liveliness of the plant (Measurement writer) and the supervisor
  /// (RunControl writer), and the realtime stale timer.
  void Watch();
  void PublishStatus(DroneState state, const std::string& detail);
  void NoteReject(dds::Reject reason, std::uint64_t step);
  bool InRun() const {
    return state_ == DroneState::kRunning || state_ == DroneState::kStale ||
           state_ == DroneState::kDisarmed ||
           (state_ == DroneState::kFailsafe && ctrl_ && started_);
  }

  DroneOptions opt_;
  dds::Participant participant_;
  dds::Topic<shoal_Measurement> t_meas_;
  dds::Topic<shoal_ThrustCommand> t_cmd_;
  dds::Topic<shoal_AcousticOut> t_acoustic_;
  dds::Topic<shoal_DroneTelemetry> t_tel_;
  dds::Topic<shoal_DroneStatus> t_status_;
  dds::Topic<shoal_RunControl> t_rc_;
  dds::Topic<shoal_ArmCommand> t_arm_;
  dds::Publisher own_pub_;
  dds::Subscriber own_sub_;
  dds::Reader<shoal_Measurement> meas_;
  dds::Writer<shoal_ThrustCommand> cmd_;
  dds::Writer<shoal_AcousticOut> acoustic_;
  dds::Writer<shoal_DroneTelemetry> tel_;
  dds::Writer<shoal_DroneStatus> status_;
  dds::Reader<shoal_RunControl> rc_;
  dds::Reader<shoal_ArmCommand> arm_;
  dds::Sample<shoal_RunControl> rc_sample_;  // the samples being taken
  dds::Sample<shoal_ArmCommand> arm_sample_;
  RunOrder order_;
  ArmOrder arm_order_;
  dds::WaitSet waitset_;
  dds::ReadCondition meas_cond_;
  dds::ReadCondition rc_cond_;
  dds::ReadCondition arm_cond_;

  std::atomic<bool> stop_{false};
  bool done_ = false;
  int exit_code_ = 0;
  std::uint64_t run_id_ = 0;
  double control_period_s_ = 0.01;
  FaultSpec faults_;
  bool realtime_ = false;
  double rate_factor_ = 1.0;
  std::uint64_t incarnation_ = 0;
  bool started_ = false;  // the run was started (or joined)
  bool armed_ = false;    // thrust on (a joining drone waits for the supervisor)
  bool arm_requested_ = false;
  bool ready_to_arm_ = false;
  double fresh_since_s_ = -1.0;  // run time since which the data has been fresh (disarmed)
  bool plant_alive_ = false, plant_lost_ = false;
  bool supervisor_alive_ = false, supervisor_lost_ = false;
  dds::RejectCounts rejects_;
  int drone_detail_leading_ = 0;  // the lead taken over, as last announced
  std::optional<OnboardController> ctrl_;
  DroneState state_ = DroneState::kStarting;
  std::uint64_t last_step_ = 0;
  std::uint32_t acoustic_sent_ = 0;
  // The outgoing samples, reused every step (no allocation in the loop).
  shoal_ThrustCommand cmd_sample_{};
  shoal_AcousticOut acoustic_sample_{};
  shoal_DroneTelemetry tel_sample_{};
  dds::TelemetryReport report_;
  std::uint64_t measurements_ = 0;          // used in this run
  std::uint64_t ignored_run_id_ = 0;        // last CONFIGURE ignored while running
  std::int64_t last_measurement_ns_ = 0;    // wall clock of the last measurement
  std::int64_t idle_since_ns_ = 0;          // wall clock the run began for this process
  std::int64_t last_status_ns_ = 0;         // wall clock of the last DroneStatus
  std::string detail_;                      // of the last DroneStatus
  std::uint64_t steps_ = 0;                 // of the run
  std::uint64_t foreign_measurements_ = 0;  // for another drone id, ignored
  Measurement m_;
  OnboardOutput out_;
};

}  // namespace shoal::app
