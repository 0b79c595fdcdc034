// SPDX-License-Identifier: Apache-2.0
#pragma once
// The supervisor's recording: joins the plant's ground truth and every
// drone's telemetry into the rows of telemetry.csv, step by step and in step
// order, feeds each written step to the run's metrics and the fleet monitor
// (who leads), and counts what never came. When a step waits and when it is
// written without what is missing is StepJoin's (sim/step_join.hpp). No DDS
// here: the node takes the samples and hands them over as domain types.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dds/adapters.hpp"
#include "scenario/scenario.hpp"
#include "sim/fleet_monitor.hpp"
#include "sim/metrics.hpp"
#include "sim/step_join.hpp"
#include "sim/telemetry.hpp"

namespace shoal::app {

class RunRecorder {
 public:
  using EventSink = std::function<void(const std::string&)>;

  /// Writes `csv_path`; `join_wait_ns`: how long a silent stream is waited for.
  RunRecorder(const Scenario& scenario, const std::string& csv_path, std::int64_t join_wait_ns,
              RunMetrics& metrics, FleetMonitor& fleet, EventSink event);

  /// The recording begins (the silence of streams not heard yet counts from here).
  void Start(std::int64_t now_ns) { join_.Start(now_ns); }
  /// The plant's truth of `step` (every vehicle, scenario order): taken
  /// (`truth` is left with a buffer to reuse).
  void Truth(std::uint64_t step, std::vector<dds::TruthRecord>& truth, std::int64_t now_ns);
  /// A truth sample that cannot be recorded (wrong vehicle count): one gap.
  void BadTruth() { ++truth_gaps_; }
  /// Drone `index`'s telemetry of one step.
  void Row(std::size_t index, int id, const dds::TelemetryReport& report, std::int64_t now_ns);
  /// Writes every pending step no longer waited for; `all`: every one.
  void Flush(bool all, std::int64_t now_ns);
  void FlushFile() { csv_.Flush(); }

  bool any_truth() const { return any_truth_; }
  std::uint64_t last_truth_step() const { return last_truth_step_; }
  std::int64_t last_truth_wall_ns() const { return last_truth_wall_ns_; }
  bool any_written() const { return any_emitted_; }
  /// Steps 0 .. next_step()-1 are written or counted as gaps.
  std::uint64_t next_step() const { return next_emit_; }
  long truth_gaps() const { return truth_gaps_; }
  long telemetry_gaps() const { return telemetry_gaps_; }
  /// The leader's flight phase, from its last written row.
  bool leader_detour() const { return leader_detour_; }
  double leader_scale() const { return leader_scale_; }

 private:
  struct StepRecord {
    bool has_truth = false;
    std::vector<dds::TruthRecord> truth;  // by scenario index
    std::vector<std::optional<TelemetryRow>> rows;
  };
  StepRecord& At(std::uint64_t step);
  bool Waiting(std::uint64_t step, const StepRecord& r, std::int64_t now_ns) const;
  void Emit(std::uint64_t step, StepRecord& r);
  /// Fills the metrics' sample of one drone from its row (the truth is set).
  void Sample(std::size_t i, const TelemetryRow& row, DroneSample& d);
  /// Events when the leader's detour or passage scaling begins or ends.
  void LeaderPhase(const OnboardOutput& out);

  const Scenario& scenario_;
  TelemetryWriter csv_;
  RunMetrics& metrics_;
  FleetMonitor& fleet_;
  EventSink event_;
  StepJoin join_;
  int leader_index_ = 0;
  std::map<std::uint64_t, StepRecord> pending_;
  std::vector<DroneSample> samples_;
  std::uint64_t next_emit_ = 0;
  bool any_emitted_ = false;  // a step was written or counted (gaps count from there)
  std::uint64_t last_truth_step_ = 0;
  bool any_truth_ = false;
  std::int64_t last_truth_wall_ns_ = 0;
  long telemetry_gaps_ = 0, truth_gaps_ = 0;
  double leader_scale_ = 1.0;
  bool leader_detour_ = false;
};

}  // namespace shoal::app
