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
#include "scenario/scenario.hpp"
#include "sim/metrics.hpp"
#include "sim/step_join.hpp"
#include "sim/telemetry.hpp"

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
  struct StepRecord {
    bool has_truth = false;
    std::vector<dds::TruthRecord> truth;  // by scenario index
    std::vector<std::optional<TelemetryRow>> rows;
  };

  void Event(const std::string& what);
  bool WaitReady();
  /// --attach: waits for the plant's status of a run in progress, takes its
  /// run id and repeats its START (so late joiners still find the run).
  bool WaitAttach();
  void WriteRunControl(shoal_RunCommand command);
  /// A drone's process is gone (its status writer lost liveliness).
  void DroneLost(int id);
  /// Arms a drone that rejoined once it reports fresh data (faults.rearm).
  void MaybeArm(const shoal_DroneStatus& s);
  void Record();
  void TakeTruth();
  void TakeTelemetry();
  /// Whether a sample carrying `drone_id` was written in that drone's
  /// partition; counts the others and logs the first few as events.
  bool FromItsDrone(dds::DroneSenders& senders, const dds_sample_info_t& info,
                    std::int32_t drone_id, const char* what);
  void TakeStatus();
  /// Writes out every pending step no longer waited for (StepJoin); `all`:
  /// every one.
  /// Then tells how far the recording is (ReportRecorded).
  void Flush(bool all);
  /// Whether a sample of this pending step may still come (StepJoin).
  bool Waiting(std::uint64_t step, const StepRecord& r) const;
  /// RecorderStatus: every kReportEverySteps recorded steps, or `now`. In
  /// lockstep the plant keeps within half the writers' history of it.
  void ReportRecorded(bool now);
  void Emit(std::uint64_t step, StepRecord& r);
  void Progress(bool final_line);
  int Finish(int code, const std::string& reason);
  StepRecord& At(std::uint64_t step);

  SupervisorOptions opt_;
  Scenario scenario_;
  std::uint64_t run_id_;
  std::string out_dir_;
  std::ofstream events_;
  std::unique_ptr<TelemetryWriter> csv_;
  RunMetrics metrics_;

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
  dds::Writer<shoal_RecorderStatus> recorder_;  // how far this recorder has written
  dds::DroneSenders tel_senders_{tel_.handle()}, dstatus_senders_{dstatus_.handle()};
  dds::WaitSet waitset_;
  dds::ReadCondition truth_cond_, tel_cond_, dstatus_cond_, pstatus_cond_;

  std::atomic<bool> stop_{false};
  std::map<int, int> index_of_;  // drone id -> scenario index
  std::string not_ready_;        // why WaitReady gave up
  std::set<int> busy_;           // drones seen running another run
  bool plant_seen_ = false;      // the plant was seen idle or in another run
  struct InputCounts {
    std::uint64_t measurements = 0, foreign = 0, rejected = 0;  // as the drone last reported them
  };
  std::vector<InputCounts> inputs_;  // by scenario index
  std::map<int, shoal_DroneState> drone_state_;
  std::map<int, std::string> drone_detail_;  // last status detail per drone
  std::optional<shoal_PlantStatus> plant_;
  bool plant_done_ = false, plant_error_ = false;
  bool plant_interrupted_ = false;  // the plant reported PLANT_INTERRUPTED
  std::int64_t plant_lost_ns_ = 0;  // wall clock its liveliness was lost (0: alive)
  std::string plant_detail_;
  std::map<std::uint64_t, StepRecord> pending_;
  StepJoin join_;                // when a pending step is written
  dds::TelemetryReport report_;  // the telemetry sample being taken
  std::uint64_t next_emit_ = 0;
  bool any_emitted_ = false;          // a step was written or counted (gaps count from there)
  std::uint64_t reported_steps_ = 0;  // next_emit_ as last told in RecorderStatus
  bool reported_any_ = false;
  std::uint64_t last_truth_step_ = 0;
  bool any_truth_ = false;
  long telemetry_gaps_ = 0, truth_gaps_ = 0;
  dds::RejectCounts rejects_;  // telemetry and status refused (wrong sender, malformed)
  std::vector<DroneSample> samples_;
  int leader_index_ = 0;
  int leader_mode_ = 0;
  double leader_scale_ = 1.0;
  bool leader_detour_ = false;
  std::int64_t wall_start_ns_ = 0;
  std::int64_t last_truth_wall_ns_ = 0;
  std::set<int> failsafe_reported_;

  // Faults: events with their times, the drones lost, hand-overs, re-arms.
  struct EventRecord {
    double t_s, wall_s;
    std::string what;
  };
  std::vector<EventRecord> event_log_;
  std::int64_t created_ns_ = 0;  // wall clock the supervisor started: the events' origin
  std::vector<int> lost_;        // ascending
  std::map<int, std::uint64_t> incarnation_;        // drone id -> its process's incarnation
  std::map<int, std::uint64_t> armed_incarnation_;  // the incarnation last armed
  int leading_ = 0;                                 // who leads, as the supervisor knows it
  long rejoins_ = 0, handovers_ = 0;
  long returns_ = 0;  // drones lost then heard again from the same process
  bool degraded_ = false;
  bool started_ = false, stop_sent_ = false;
  std::uint64_t attached_at_step_ = 0;
  dds::Topic<shoal_ArmCommand> t_arm_;  // before its writers: deleted after them
  std::vector<std::unique_ptr<dds::Publisher>> arm_pubs_;
  std::vector<std::unique_ptr<dds::Writer<shoal_ArmCommand>>> arm_writers_;  // by scenario index
};

}  // namespace shoal::app
