// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shell of shoal-supervisor: configures and starts a run over DDS,
// records GroundTruth and DroneTelemetry, shows progress and writes the run
// folder (telemetry.csv, events.log, summary.json, scene.json, figures).

#include <atomic>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dds/adapters.hpp"
#include "dds/rejects.hpp"
#include "dds/shoal_dds.hpp"
#include "dds/status_adapters.hpp"
#include "record/mcap_sink.hpp"
#include "record/run_observer.hpp"
#include "run_recorder.hpp"
#include "scenario/scenario.hpp"
#include "sim/fleet_monitor.hpp"
#include "sim/metrics.hpp"
#include "sim/run_status.hpp"
#include "sim/verdict.hpp"

namespace shoal::app {

struct SupervisorOptions {
  std::string scenario_path;
  std::string out_dir;
  dds_domainid_t domain = 0;
  std::optional<dds::SecurityFiles> security;  ///< DDS Security (checked), or none
  dds_duration_t liveliness_lease = shoal::dds::kDefaultLivelinessLease;
  std::optional<ClockMode> clock;  ///< overrides the scenario's
  double rate_factor = 1.0;        ///< realtime: simulated seconds per wall second
  double ready_timeout_s = 30.0;   ///< wait for the plant and every drone to be READY
  double stall_timeout_s = 30.0;   ///< abort when no ground truth arrives for this long
  std::string plot_script;         ///< python script making the figures; empty: none
  bool progress = true;            ///< one status line per second on stderr
  /// Record the run in progress instead of starting one (the previous
  /// supervisor died): the run id comes from the plant's status.
  bool attach = false;
  /// Record every topic into <out>/run.mcap (record/mcap_sink.hpp).
  bool record_mcap = true;
};

class SupervisorNode {
 public:
  /// Loads and validates the scenario (throws ScenarioError) and creates the
  /// DDS entities (throws dds::Error).
  explicit SupervisorNode(const SupervisorOptions& options);
  SupervisorNode(const SupervisorNode&) = delete;
  SupervisorNode& operator=(const SupervisorNode&) = delete;

  /// Runs the whole run; returns 0 on success, 3 when the run failed (a drone
  /// missing, a collision, misses, a plant error), 4 when it completed
  /// degraded (drones were lost and the rest flew on: no collision), 130
  /// when interrupted. The run folder is written in every case.
  int Run();
  void Wake();

 private:
  /// What the supervisor knows of the plant, from its statuses and liveliness.
  struct PlantView {
    std::optional<PlantStatusReport> status;  ///< its last status in this run
    bool seen = false;                        ///< seen idle or in another run
    bool done = false, error = false;
    bool interrupted = false;  ///< it reported INTERRUPTED
    std::int64_t lost_ns = 0;  ///< wall clock its liveliness was lost (0: alive)
    std::string detail;        ///< why it failed
  };
  struct InputCounts {
    std::uint64_t measurements = 0, foreign = 0, rejected = 0;  // as the drone last reported them
  };

  void Event(const std::string& what);
  double RunTime() const;
  bool WaitReady();
  /// Why the run cannot start yet ("" when it can), for the time-out message.
  std::string NotReadyYet() const;
  /// --attach: waits for the plant's status of a run in progress, takes its
  /// run id and repeats its START (so late joiners still find the run).
  bool WaitAttach();
  void WriteRunControl(RunCommand command);
  void SendArm(const ArmOrder& a);
  void TakeTruth();
  void TakeTelemetry();
  /// Whether a sample carrying `drone_id` was written in that drone's
  /// partition; counts the others and logs the first few as events.
  bool FromItsDrone(dds::DroneSenders& senders, const dds_sample_info_t& info,
                    std::int32_t drone_id, const char* what);
  void TakeStatus();
  void TakeDroneStatus();
  void TakePlantStatus();
  void OnPlantStatus(const PlantStatusReport& s);
  /// Writes the steps no longer waited for, then tells how far it is.
  void Flush(bool all);
  /// RecorderStatus: every kReportEverySteps recorded steps, or `now`. In
  /// lockstep the plant keeps within half the writers' history of it.
  void ReportRecorded(bool now);
  void Progress(bool final_line);
  /// The loop of a started run; returns how it ended.
  int Record();
  /// Drains the truth and telemetry of the steps up to `last` still on
  /// their way when the plant ends (DONE or interrupted; a short grace).
  void Drain(std::uint64_t last);
  /// The drones react to a lost plant within the same lease: waits (at most
  /// one second) for their failsafe states before the run ends.
  void AwaitFailsafes();
  int Finish(int code, const std::string& reason);
  /// summary.json without the verdict: the metrics and what the transport,
  /// the fleet and the plant reported.
  nlohmann::json Summarize();
  void AddDelivery(nlohmann::json& s) const;
  void AddFaults(nlohmann::json& s) const;
  Verdict Judge(int code, const std::string& reason, const nlohmann::json& s) const;
  void DrawFigures();
  /// Starts recording run.mcap (once the run id is known).
  void StartMcap();
  /// Stops the observer: run.mcap has every sample; its figures go to the summary.
  void StopMcap(nlohmann::json& summary);
  void CloseMcap(const std::string& result, const std::string& reason);

  SupervisorOptions opt_;
  Scenario scenario_;
  std::uint64_t run_id_;
  std::string out_dir_;
  std::ofstream events_;
  RunMetrics metrics_;
  FleetMonitor fleet_;
  std::unique_ptr<RunRecorder> recorder_;

  dds::Participant participant_;
  dds::Topic<shoal_GroundTruth> t_truth_;
  dds::Topic<shoal_DroneTelemetry> t_tel_;
  dds::Topic<shoal_DroneStatus> t_dstatus_;
  dds::Topic<shoal_PlantStatus> t_pstatus_;
  dds::Topic<shoal_RunControl> t_rc_;
  dds::Topic<shoal_RecorderStatus> t_recorder_;
  dds::Subscriber drones_sub_;  // "drone/*": every drone's telemetry and status
  dds::Reader<shoal_GroundTruth> truth_;
  dds::Reader<shoal_DroneTelemetry> tel_;
  dds::Reader<shoal_DroneStatus> dstatus_;
  dds::Reader<shoal_PlantStatus> pstatus_;
  dds::Writer<shoal_RunControl> rc_;
  dds::Writer<shoal_RecorderStatus> recorder_status_;  // how far this recorder has written
  dds::DroneSenders tel_senders_{tel_.handle()}, dstatus_senders_{dstatus_.handle()};
  dds::WaitSet waitset_;
  dds::ReadCondition truth_cond_, tel_cond_, dstatus_cond_, pstatus_cond_;

  std::atomic<bool> stop_{false};
  std::map<int, int> index_of_;      // drone id -> scenario index
  std::string not_ready_;            // why WaitReady gave up
  std::vector<InputCounts> inputs_;  // by scenario index
  PlantView plant_;
  std::vector<dds::TruthRecord> truth_scratch_;  // the truth sample being taken
  dds::TelemetryReport report_;                  // the telemetry sample being taken
  DroneStatusReport drone_status_;               // the status sample being taken
  std::uint64_t reported_steps_ = 0;             // recorded steps as last told in RecorderStatus
  bool reported_any_ = false;
  dds::RejectCounts rejects_;  // telemetry and status refused (wrong sender, malformed)
  std::int64_t wall_start_ns_ = 0;

  struct EventRecord {
    double t_s, wall_s;
    std::string what;
  };
  std::vector<EventRecord> event_log_;
  std::int64_t created_ns_ = 0;  // wall clock the supervisor started: the events' origin
  bool started_ = false;
  std::uint64_t attached_at_step_ = 0;
  dds::Topic<shoal_ArmCommand> t_arm_;  // before its writers: deleted after them
  std::vector<std::unique_ptr<dds::Publisher>> arm_pubs_;
  std::vector<std::unique_ptr<dds::Writer<shoal_ArmCommand>>> arm_writers_;  // by scenario index
  std::unique_ptr<record::McapSink> mcap_;         // run.mcap; none with --no-mcap
  std::unique_ptr<record::RunObserver> observer_;  // feeds mcap_ (after it: stops first)
};

}  // namespace shoal::app
