// SPDX-License-Identifier: Apache-2.0
// The end of a run: summary.json (the metrics, what the transport, the fleet
// and the plant reported), the verdict (sim/verdict.hpp) and the figures.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "app/process.hpp"
#include "sim/harness.hpp"
#include "supervisor_node.hpp"

namespace shoal::app {

int SupervisorNode::Finish(int code, const std::string& reason) {
  fleet_.Stopping();
  WriteRunControl(RunCommand::kStop);
  Flush(true);
  recorder_->FlushFile();
  nlohmann::json s = Summarize();
  StopMcap(s);
  const Verdict verdict = Judge(code, reason, s);
  s["result"] = verdict.result;
  s["reason"] = verdict.reason;
  s["failed_by"] = verdict.failed_by;
  WriteJson(s, out_dir_ + "/summary.json");
  Event(fmt::format("run end: {} ({})", verdict.result, verdict.reason));
  CloseMcap(verdict.result, verdict.reason);
  DrawFigures();
  std::printf("%s\n", s.dump(2).c_str());
  std::printf("run folder: %s\n", std::filesystem::absolute(out_dir_).string().c_str());
  std::fflush(stdout);
  return verdict.code;
}

nlohmann::json SupervisorNode::Summarize() {
  const double wall = static_cast<double>(WallNs() - wall_start_ns_) * 1e-9;
  const std::optional<PlantStatusReport>& plant = plant_.status;
  if (plant) {  // the plant counts the misses and times the loop
    metrics_.AddMiss(plant->misses);
    if (plant->latency_samples > 0) {
      metrics_.SetLatency(plant->latency_p50_us, plant->latency_p99_us, plant->latency_max_us,
                          static_cast<long>(plant->latency_samples));
    }
  }
  nlohmann::json s = metrics_.Summary(wall);
  s["mode"] = "distributed";
  s["run_id"] = fmt::format("{:#x}", run_id_);
  s["domain"] = opt_.domain;
  s["telemetry_gaps"] = recorder_->telemetry_gaps();
  s["truth_gaps"] = recorder_->truth_gaps();
  AddDelivery(s);
  s["rejected_by_reason"] = {{"supervisor", rejects_.Text()}};
  s["rejected_samples"] = {{"supervisor", rejects_.total()},
                           {"plant", plant ? plant->rejected_samples : 0}};
  if (plant) {
    s["lost_drones"] = plant->lost_drones;
    if (plant->latency_samples > 0) {
      s["step_start_lateness_us"] = {{"p99", plant->start_lateness_p99_us},
                                     {"max", plant->start_lateness_max_us}};
      s["late_commands"] = plant->late_commands;
    }
  }
  if (scenario_.clock == ClockMode::kRealtime) s["rate_factor"] = opt_.rate_factor;
  AddFaults(s);
  if (opt_.attach) s["attached_at_step"] = attached_at_step_;
  nlohmann::json events = nlohmann::json::array();
  for (const EventRecord& e : event_log_)
    events.push_back({{"t_s", e.t_s}, {"wall_s", e.wall_s}, {"what", e.what}});
  s["events"] = events;
  return s;
}

void SupervisorNode::AddDelivery(nlohmann::json& s) const {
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
  if (expected > 0 && plant_.status) {
    s["delivery"] = {{"measurements_used_fraction", static_cast<double>(used) / expected},
                     {"commands_in_time_fraction",
                      std::max(0.0, 1.0 - static_cast<double>(plant_.status->misses) / expected)}};
  } else {
    s["delivery"] = nullptr;
  }
}

void SupervisorNode::AddFaults(nlohmann::json& s) const {
  // What was lost, who led, what came back.
  nlohmann::json lost = nlohmann::json::array();
  for (int id : fleet_.lost()) lost.push_back(id);
  s["faults"] = {{"lost_drones", lost},
                 {"handovers", fleet_.handovers()},
                 {"rejoins", fleet_.rejoins()},
                 {"returns", fleet_.returns()},
                 {"leader", fleet_.leading()},
                 {"cut_off_from_reference", CutOffFromReference(scenario_, fleet_.lost())}};
  nlohmann::json fragile = nlohmann::json::array();
  for (const SinglePointOfFailure& w : SinglePointsOfFailure(scenario_))
    fragile.push_back({{"lost", w.lost}, {"cut_off", w.cut_off}});
  s["faults"]["single_points_of_failure"] = fragile;
}

Verdict SupervisorNode::Judge(int code, const std::string& reason, const nlohmann::json& s) const {
  VerdictInput in;
  in.code = code;
  in.reason = reason;
  // The plant's count: drones it lost that this supervisor did not see go
  // (they left before it attached, or came back before it noticed).
  in.degraded = fleet_.degraded() || (plant_.status && plant_.status->drones_ever_lost > 0);
  in.rejoins = static_cast<int>(fleet_.rejoins());
  in.returns = static_cast<int>(fleet_.returns());
  in.handovers = static_cast<int>(fleet_.handovers());
  in.leading = fleet_.leading();
  in.lost = fleet_.lost();
  in.cut_off = CutOffFromReference(scenario_, fleet_.lost());
  in.collisions = s["collisions"].get<int>();
  in.below_d_in = metrics_.below_d_in_reason();
  in.unstable = metrics_.unstable();
  in.unstable_t_s = metrics_.unstable_time();
  in.lockstep = scenario_.clock == ClockMode::kLockstep;
  in.misses = s["misses"].get<long>();
  if (s["delivery"].is_object())
    in.commands_in_time = s["delivery"]["commands_in_time_fraction"].get<double>();
  in.failsafes = s["failsafes"].get<int>();
  in.truth_gaps = recorder_->truth_gaps();
  in.telemetry_gaps = recorder_->telemetry_gaps();
  return JudgeRun(in);
}

void SupervisorNode::DrawFigures() {
  if (opt_.plot_script.empty() || !recorder_->any_truth()) return;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' >> '{}/events.log' 2>&1",
                                      opt_.plot_script, out_dir_, out_dir_);
  events_.close();
  const int rc = std::system(cmd.c_str());
  events_.open(out_dir_ + "/events.log", std::ios::app);
  if (rc != 0) Event(fmt::format("figures: plot script failed (status {})", rc));
}

void SupervisorNode::StartMcap() {
  if (!opt_.record_mcap || observer_) return;
  const std::string path = out_dir_ + "/run.mcap";
  try {
    mcap_ = std::make_unique<record::McapSink>(path);
  } catch (const std::exception& e) {
    Event(fmt::format("run.mcap: not recorded: {}", e.what()));
    return;
  }
  record::ObserverOptions o;
  o.run_id = run_id_;
  o.scenario = &scenario_;
  try {
    observer_ = std::make_unique<record::RunObserver>(
        participant_, dds::QosOptions{opt_.liveliness_lease, dds::kRecorderReaderDepth}, o, *mcap_);
  } catch (const dds::Error& e) {
    // E.g. a keystore whose grant does not let the supervisor read every topic.
    Event(fmt::format("run.mcap: not recorded: {}", e.what()));
    mcap_.reset();
    return;
  }
  observer_->Start();
}

void SupervisorNode::StopMcap(nlohmann::json& s) {
  if (!observer_) return;
  observer_->Stop();
  std::vector<int> ids;
  for (const VehicleSpec& v : scenario_.vehicles) ids.push_back(v.id);
  const auto steps = s.value("steps", std::uint64_t{0});
  // Every per-step channel that holds fewer messages than the run's steps,
  // named: the record says what it lacks.
  const auto short_channels = record::ShortChannels(mcap_->file(), ids, steps);
  s["mcap"] = {{"file", "run.mcap"},
               {"messages", mcap_->messages()},
               {"undecodable", observer_->undecodable()},
               {"short_channels", short_channels},
               {"error", mcap_->error()}};
  for (const auto& [topic, n] : short_channels)
    Event(fmt::format("run.mcap: {} holds {} messages for {} steps", topic, n, steps));
  if (!mcap_->error().empty()) Event("run.mcap: " + mcap_->error());
}

void SupervisorNode::CloseMcap(const std::string& result, const std::string& reason) {
  if (!mcap_) return;
  mcap_->Finish({{"scenario.yaml", "application/yaml", scenario_.source},
                 {"scene.json", "application/json", out_dir_ + "/scene.json"},
                 {"summary.json", "application/json", out_dir_ + "/summary.json"},
                 {"events.log", "text/plain", out_dir_ + "/events.log"}},
                {{"run_id", fmt::format("{:#x}", run_id_)},
                 {"scenario", scenario_.name},
                 {"result", result},
                 {"reason", reason}});
  observer_.reset();
  mcap_.reset();
}

}  // namespace shoal::app
