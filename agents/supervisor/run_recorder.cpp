// SPDX-License-Identifier: Apache-2.0
#include "run_recorder.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "control/onboard_controller.hpp"

namespace shoal::app {

RunRecorder::RunRecorder(const Scenario& scenario, const std::string& csv_path,
                         std::int64_t join_wait_ns, RunMetrics& metrics, FleetMonitor& fleet,
                         EventSink event)
    : scenario_(scenario),
      csv_(csv_path),
      metrics_(metrics),
      fleet_(fleet),
      event_(std::move(event)),
      join_(scenario.vehicles.size(), join_wait_ns),
      samples_(scenario.vehicles.size()) {
  for (std::size_t k = 0; k < scenario_.vehicles.size(); ++k)
    if (scenario_.vehicles[k].leader) leader_index_ = static_cast<int>(k);
}

RunRecorder::StepRecord& RunRecorder::At(std::uint64_t step) {
  StepRecord& r = pending_[step];
  if (r.rows.empty()) r.rows.resize(scenario_.vehicles.size());
  return r;
}

void RunRecorder::Truth(std::uint64_t step, std::vector<dds::TruthRecord>& truth,
                        std::int64_t now_ns) {
  join_.Truth(step, now_ns);
  if (step < next_emit_) return;  // too late, already written
  StepRecord& r = At(step);
  r.has_truth = true;
  r.truth.swap(truth);
  any_truth_ = true;
  last_truth_step_ = std::max(last_truth_step_, step);
  last_truth_wall_ns_ = now_ns;
}

void RunRecorder::Row(std::size_t index, int id, const dds::TelemetryReport& report,
                      std::int64_t now_ns) {
  join_.Telemetry(index, report.step, now_ns);
  if (report.step < next_emit_) return;
  TelemetryRow row;
  row.step = report.step;
  row.t_s = report.t_s;
  row.id = id;
  row.out = report.out;
  At(report.step).rows[index] = row;
}

bool RunRecorder::Waiting(std::uint64_t step, const StepRecord& r, std::int64_t now_ns) const {
  if (!r.has_truth && join_.ExpectTruth(step, now_ns)) return true;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    if (r.rows[i]) continue;
    const bool lost = fleet_.IsLost(scenario_.vehicles[i].id);
    if (join_.ExpectRow(i, step, lost, now_ns)) return true;
  }
  return false;
}

void RunRecorder::Flush(bool all, std::int64_t now_ns) {
  while (!pending_.empty()) {
    auto it = pending_.begin();
    StepRecord& r = it->second;
    if (!all && Waiting(it->first, r, now_ns)) break;
    // Steps of which nothing at all arrived (a recorder starved past the
    // readers' history): counted and told, never silently skipped. An
    // attached supervisor starts where the run is.
    if (any_emitted_ && it->first > next_emit_) {
      truth_gaps_ += static_cast<long>(it->first - next_emit_);
      event_(fmt::format("steps {}-{}: neither truth nor telemetry arrived (not recorded)",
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
}

void RunRecorder::Emit(std::uint64_t step, StepRecord& r) {
  const double t = static_cast<double>(step) * scenario_.ControlPeriod();
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    DroneSample& d = samples_[i];
    d.id = scenario_.vehicles[i].id;
    const dds::TruthRecord& truth = r.truth[i];
    d.eta = truth.state.eta;
    d.nu = truth.state.nu;
    d.z = truth.state.z;
    d.valid = r.rows[i].has_value();
    if (!d.valid) {
      ++telemetry_gaps_;
      csv_.Write(TruthOnlyRow(step, t, d.id, truth.state, truth.tau_applied, truth.tau_applied_z));
      continue;
    }
    TelemetryRow& row = *r.rows[i];
    row.truth = truth.state;
    row.tau_applied = truth.tau_applied;
    row.tau_applied_z = truth.tau_applied_z;
    csv_.Write(row);
    Sample(i, row, d);
  }
  metrics_.Add(t, samples_);
}

void RunRecorder::Sample(std::size_t i, const TelemetryRow& row, DroneSample& d) {
  d.tau_cmd = row.out.tau;
  d.tau_applied = row.tau_applied;
  d.e_psi = row.out.terms.e[2];
  d.c = row.out.terms.c;
  d.w_norm = row.out.terms.w_norm;
  d.s = row.out.terms.s;
  d.formation_scale = row.out.formation_scale;
  d.detour_active = row.out.detour_active;
  // Who leads, from the telemetry (reliable, deep): a successor's rows carry
  // the successor bit while it leads.
  fleet_.OnRow(i, d.id, (row.out.mode & kModeSuccessor) != 0);
  if (static_cast<int>(i) == leader_index_) LeaderPhase(row.out);
}

void RunRecorder::LeaderPhase(const OnboardOutput& out) {
  if (out.detour_active != leader_detour_)
    event_(out.detour_active ? "leader: obstacle detour begins" : "leader: detour ends");
  if ((out.formation_scale < 1.0) != (leader_scale_ < 1.0)) {
    event_(out.formation_scale < 1.0 ? "formation: shrinking for a passage"
                                     : "formation: back to full size");
  }
  leader_detour_ = out.detour_active;
  leader_scale_ = out.formation_scale;
}

}  // namespace shoal::app
