// SPDX-License-Identifier: Apache-2.0
#pragma once
// RowFeed: the view of a run that has no topics to observe — the in-process
// harness (shoal-sim) — fed from its telemetry rows.
//
// The harness hands over one TelemetryRow per drone and step, the drones in
// the scenario's order. A step's rows complete its ground truth: the feed
// then gives the model that step's truth and each drone's report, as the
// observer of a distributed run does from GroundTruth and DroneTelemetry.
// Start() and Finish() stand for what the supervisor and the plant say at
// either end (START, every drone RUNNING at the first step; the drones and
// the plant DONE, STOP). The run clock is the rows' time.

#include <cstdint>
#include <vector>

#include "sim/telemetry.hpp"
#include "view/view_model.hpp"

namespace shoal::view {

class RowFeed {
 public:
  /// `model` and `sink` outlive the feed; `drones` is the scenario's count.
  RowFeed(ViewModel& model, std::uint64_t run_id, std::size_t drones, ViewModel::Sink sink);

  void Start();
  /// One drone's row; a step's last row passes the whole step to the model.
  /// A row of another step than the one being gathered starts that step
  /// afresh (the rows gathered so far are passed on first).
  void OnRow(const TelemetryRow& row);
  /// The run ended at its last row.
  void Finish();

 private:
  void Flush();

  ViewModel& model_;
  std::uint64_t run_id_;
  std::size_t drones_;
  ViewModel::Sink sink_;
  std::vector<TelemetryRow> rows_;  // of the step being gathered
  std::vector<VehiclePose> poses_;
  std::vector<int> ids_;  // the drones of the first step
  std::uint64_t last_step_ = 0;
  std::int64_t last_stamp_ns_ = 0;
};

/// The view's pose of a vehicle from its state (NED; body-frame u, v).
VehiclePose PoseOf(int id, const VehicleState& s);

}  // namespace shoal::view
