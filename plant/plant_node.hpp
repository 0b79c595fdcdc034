// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shell of shoal-plant: the simulated world (common/sim) behind DDS. It
// publishes each drone's Measurement in that drone's partition, applies the
// drones' ThrustCommands (zero-order hold, saturated), relays AcousticOut
// messages through the world's acoustic channel and publishes GroundTruth.

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include "dds/adapters.hpp"
#include "dds/recorder_window.hpp"
#include "dds/rejects.hpp"
#include "dds/shoal_dds.hpp"
#include "dds/status_adapters.hpp"
#include "scenario/scenario.hpp"
#include "sim/command_watchdog.hpp"
#include "sim/loop_timing.hpp"
#include "sim/world.hpp"

namespace shoal::app {

struct PlantOptions {
  dds_domainid_t domain = 0;
  std::optional<dds::SecurityFiles> security;  ///< DDS Security (checked), or none
  dds_duration_t liveliness_lease = shoal::dds::kDefaultLivelinessLease;
  double step_timeout_s = 2.0;  ///< lockstep: wall-clock wait for a drone's command
  int lost_after_misses = 3;    ///< consecutive misses after which a drone is lost
  /// realtime: a drone whose last command is older than this (run time) gets
  /// zero thrust until it answers again, as a vehicle's thrusters time out
  /// without commands.
  double thrust_timeout_s = 0.5;
  double match_timeout_s = 20.0;  ///< wait for every drone and the supervisor to match
  double stop_timeout_s = 30.0;   ///< after the run, wait this long for STOP
  /// lockstep: the longest wall-clock wait for a recorder that does not move
  /// before the run goes on without waiting for it
  double recorder_wait_s = 10.0;
};

class PlantNode {
 public:
  explicit PlantNode(const PlantOptions& options);
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

  /// 0: run completed; 1: error; 130: interrupted.
  int Run();
  void Wake();

 private:
  struct Drone {
    int id = 0;
    std::unique_ptr<dds::Publisher> pub;
    std::unique_ptr<dds::Writer<shoal_Measurement>> writer;
    Vector3d tau = Vector3d::Zero();  // held command (X, Y, N)
    double tau_z = 0.0;               // held heave command (6-DOF)
    void ZeroThrust() {
      tau.setZero();
      tau_z = 0.0;
    }
    bool got = false;  // command for the current step received
    // Acoustic messages the drone says it has sent in this run (cumulative,
    // from its latest command) and those received here so far.
    std::uint32_t acoustic_sent = 0, acoustic_received = 0;
    bool answered = false;     ///< command and acoustic messages of this step all in
    CommandWatchdog watchdog;  // misses in a row, time-outs (set up at configure)
    bool lost = false;
    bool ever_lost = false;  // lost at least once in this run
    bool awaited = false;    // the current step waits for its answer
    int index = 0;           // in the world
    std::int64_t published_wall_ns = 0;
  };

  bool Configure(const RunOrder& rc);
  /// Handshake: every drone's Measurement reader, every drone's command
  /// writer and the supervisor's GroundTruth reader must have matched before
  /// the first (volatile) sample is written. False when the supervisor
  /// stopped the run or the time-out passed (the plant says who is missing).
  bool WaitMatched();
  bool WaitForStart();
  /// Takes the run control: whether STOP was said for this run (so far).
  bool TakeStop();
  /// Steps the world until the run's end, a STOP or a signal; t0: its start.
  void Fly(std::int64_t t0);
  /// After the run: stays until the supervisor says STOP (or the time-out),
  /// so reliable samples still in flight are delivered before the writers go.
  void Linger();
  void Step(bool realtime, std::int64_t window_end_wall_ns);
  /// The drones' commands for step `step` (checked; held, zeroed or counted late).
  void TakeCommands(std::uint64_t step);
  /// The drones' acoustic messages, for the world's channel (checked).
  void TakeAcoustic();
  /// Acts on the watchdog's outcome for an awaited drone at the end of step k.
  void Watch(Drone& d, std::uint64_t k, const CommandWatchdog::Outcome& o);
  /// A drone's process is gone (its command writer lost liveliness, or it
  /// missed too many steps): stop waiting for it, zero its thrust, tell the
  /// others (the lost roster in every measurement; a successor may lead).
  void MarkLost(Drone& d, const std::string& why);
  /// A lost drone answers again (restarted, or resumed): wait for it again.
  void MarkBack(Drone& d);
  /// Notes the supervisor going and coming back (its RunControl liveliness).
  void WatchSupervisor();
  /// Takes the recorder's progress reports of this run (checked, counted).
  void TakeRecorderStatus();
  /// Lockstep: holds step k back while the recorder is a window behind
  /// (common/dds/recorder_window.hpp), until it catches up, goes, the run is
  /// stopped or recorder_wait_s passed without progress.
  void WaitForRecorder(std::uint64_t k);
  void NoteReject(dds::Reject reason, const char* what, std::int32_t drone_id);
  /// Whether a sample carrying `drone_id` was written in that drone's
  /// partition; counts and logs (rate-limited) the ones that were not.
  bool FromItsDrone(dds::DroneSenders& senders, const dds_sample_info_t& info,
                    std::int32_t drone_id, const char* what);
  void PublishTruth();
  void PublishStatus(PlantState state, const std::string& detail);
  /// Counts drone `d` as answered for this step once its command and every
  /// acoustic message it says it sent are in (O(1): the step's wait checks a
  /// counter, not every drone, on each wake-up).
  void NoteAnswer(Drone& d);

  PlantOptions opt_;
  dds::Participant participant_;
  dds::Topic<shoal_Measurement> t_meas_;
  dds::Topic<shoal_ThrustCommand> t_cmd_;
  dds::Topic<shoal_AcousticOut> t_acoustic_;
  dds::Topic<shoal_GroundTruth> t_truth_;
  dds::Topic<shoal_PlantStatus> t_status_;
  dds::Topic<shoal_RunControl> t_rc_;
  dds::Topic<shoal_RecorderStatus> t_recorder_;
  dds::Subscriber drones_sub_;
  dds::Reader<shoal_ThrustCommand> cmd_;
  dds::Reader<shoal_AcousticOut> acoustic_;
  dds::DroneSenders cmd_senders_{cmd_.handle()}, acoustic_senders_{acoustic_.handle()};
  dds::Writer<shoal_GroundTruth> truth_;
  dds::Writer<shoal_PlantStatus> status_;
  dds::Reader<shoal_RunControl> rc_;
  dds::Reader<shoal_RecorderStatus> recorder_;
  dds::WaitSet waitset_;
  dds::ReadCondition cmd_cond_;
  dds::ReadCondition acoustic_cond_;
  dds::ReadCondition rc_cond_;
  dds::ReadCondition recorder_cond_;

  std::atomic<bool> stop_{false};
  bool stop_requested_ = false;   // RunControl STOP for this run
  bool supervisor_gone_ = false;  // the supervisor's RunControl writer lost its liveliness
  std::uint64_t run_id_ = 0;
  ClockMode clock_ = ClockMode::kLockstep;
  double rate_factor_ = 1.0;
  std::optional<Scenario> scenario_;
  std::optional<World> world_;
  std::vector<Drone> drones_;
  std::vector<std::pair<int, AcousticMessage>> acoustic_inbox_;
  long misses_ = 0, late_ = 0;
  dds::RecorderWindow recorder_window_;
  long recorder_waits_ = 0;  // steps held back for the recorder in this run
  double recorder_wait_total_s_ = 0.0, recorder_wait_max_s_ = 0.0;
  dds::RejectCounts rejects_;
  int active_leader_ = 0;                    // the world's, as last reported
  std::size_t answered_ = 0;                 ///< drones answered in the current step (NoteAnswer)
  std::size_t awaited_ = 0;                  ///< drones the current step waits for
  LoopTiming timing_;                        // realtime: command latencies and step-start lateness
  dds::Sample<shoal_RunControl> rc_sample_;  // the run control being taken
  RunOrder order_;
  RecorderProgress progress_;
  Measurement m_;
  dds::Sample<shoal_Measurement> wire_;
  dds::Sample<shoal_GroundTruth> truth_sample_;
  std::vector<dds::TruthRecord> truth_records_;  // reused every step
};

}  // namespace shoal::app
