// SPDX-License-Identifier: Apache-2.0
#include "view/row_feed.hpp"

#include <cmath>
#include <utility>

#include "sim/run_status.hpp"

namespace shoal::view {
namespace {

std::int64_t StampOf(double t_s) { return std::llround(t_s * 1e9); }

}  // namespace

VehiclePose PoseOf(int id, const VehicleState& s) {
  return {id, s.eta.x(), s.eta.y(), s.z, s.phi, s.theta, s.eta.z(), s.nu.x(), s.nu.y()};
}

RowFeed::RowFeed(ViewModel& model, std::uint64_t run_id, std::size_t drones, ViewModel::Sink sink)
    : model_(model), run_id_(run_id), drones_(drones), sink_(std::move(sink)) {
  rows_.reserve(drones_);
  poses_.reserve(drones_);
}

void RowFeed::Start() { model_.OnRunCommand(RunCommand::kStart, sink_); }

void RowFeed::OnRow(const TelemetryRow& row) {
  if (!rows_.empty() && rows_.front().step != row.step) Flush();
  rows_.push_back(row);
  if (rows_.size() == drones_) Flush();
}

void RowFeed::Flush() {
  if (rows_.empty()) return;
  const std::uint64_t step = rows_.front().step;
  const std::int64_t stamp = StampOf(rows_.front().t_s);
  if (ids_.empty()) {
    // The first step: every drone is flying (the supervisor armed it).
    for (const TelemetryRow& r : rows_) {
      ids_.push_back(r.id);
      model_.OnDroneStatus(r.id, DroneState::kRunning, "", stamp, sink_);
    }
  }
  poses_.clear();
  for (const TelemetryRow& r : rows_) poses_.push_back(PoseOf(r.id, r.truth));
  model_.OnTruth(step, stamp, poses_, sink_);
  for (const TelemetryRow& r : rows_)
    model_.OnTelemetry(
        {r.id, step, stamp, r.out.mode, r.out.delta.x(), r.out.delta.y(), r.out.formation_scale},
        sink_);
  last_step_ = step;
  last_stamp_ns_ = stamp;
  rows_.clear();
}

void RowFeed::Finish() {
  Flush();
  for (const int id : ids_) model_.OnDroneStatus(id, DroneState::kDone, "", last_stamp_ns_, sink_);
  PlantStatusReport done;
  done.run_id = run_id_;
  done.step = last_step_;
  done.t_s = static_cast<double>(last_stamp_ns_) * 1e-9;
  done.state = PlantState::kDone;
  model_.OnPlantStatus(done, sink_);
  model_.OnRunCommand(RunCommand::kStop, sink_);
}

}  // namespace shoal::view
