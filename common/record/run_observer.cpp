// SPDX-License-Identifier: Apache-2.0
#include "record/run_observer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <vector>

#include "dds/status_adapters.hpp"
#include "shoal_idl.h"

namespace shoal::record {
namespace {

constexpr dds_attach_t kTapToken = 1;

/// The topic's name without "shoal/": "GroundTruth".
std::string_view ShortName(const dds::TapTopic& t) {
  std::string_view n = t.info->name;
  const std::size_t slash = n.rfind('/');
  return slash == std::string_view::npos ? n : n.substr(slash + 1);
}

bool Is(const dds::TapSample& s, std::string_view topic) { return s.topic->info->name == topic; }

}  // namespace

std::string ChannelTopic(const dds::TapTopic& topic, std::int32_t drone_id) {
  if (!topic.per_drone) return "/shoal/" + std::string(ShortName(topic));
  return "/shoal/drone/" + std::to_string(drone_id) + "/" + std::string(ShortName(topic));
}

RunObserver::RunObserver(const dds::Participant& participant, const dds::QosOptions& qos,
                         ObserverOptions options, ObserverSink& sink)
    : opt_(options),
      sink_(sink),
      tap_(participant, qos, opt_.delivery),
      waitset_(participant),
      view_sink_([this](const view::ViewMessage& m) { sink_.OnView(m); }) {
  tap_.Attach(waitset_, kTapToken);
  if (opt_.run_id) {
    if (opt_.scenario == nullptr)
      throw std::invalid_argument("RunObserver: run id without scenario");
    run_id_ = *opt_.run_id;
    scenario_ = opt_.scenario;
    model_ = std::make_unique<view::ViewModel>(*scenario_, run_id_, opt_.every_steps);
    sink_.OnRun(run_id_, *scenario_, *model_);
  }
}

RunObserver::~RunObserver() { Stop(); }

void RunObserver::Start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { Loop(); });
}

void RunObserver::Stop() {
  if (thread_.joinable()) {
    stop_ = true;
    (void)waitset_.Wake();
    thread_.join();
  }
}

std::uint64_t RunObserver::undecodable() const noexcept { return tap_.undecodable(); }

std::string RunObserver::problem() const {
  std::lock_guard<std::mutex> lock(problem_mutex_);
  return problem_;
}

// Batches: after data arrives the thread sleeps kBatch before it takes, so
// one wake-up takes about kBatch's worth of samples instead of waking for
// each (the readers' depth holds far more than that).
void RunObserver::Loop() {
  constexpr auto kBatch = std::chrono::milliseconds(10);
  const auto visit = [this](const dds::TapSample& s) { Visit(s); };
  std::array<dds_attach_t, 16> triggered{};
  while (!stop_) {
    (void)waitset_.Wait(DDS_MSECS(200), triggered);
    if (stop_) break;
    std::this_thread::sleep_for(kBatch);
    if (tap_.TakeAll(visit) < 0) spdlog::warn("observer: a take failed");
  }
  // What arrived before the stop is still handed over.
  (void)tap_.TakeAll(visit);
}

void RunObserver::Visit(const dds::TapSample& s) {
  if (!s.valid) {
    spdlog::debug("observer: {} notice for drone {} (instance state {})", s.topic->info->name,
                  s.drone_id, static_cast<int>(s.instance_state));
    // A drone's status writer gone: the drone is lost (its liveliness lease;
    // Cyclone disposes the instance, or leaves it without writers).
    if (model_ && Is(s, dds::kDroneStatusTopic) && s.instance_state != DDS_IST_ALIVE) {
      spdlog::info("observer: drone {}: its status writer is gone (lost)", s.drone_id);
      model_->OnDroneGone(s.drone_id, view_sink_);
    }
    return;
  }
  if (Is(s, dds::kRunControlTopic) && !opt_.run_id) OnRunControl(s);
  // Samples of no run yet (a drone's STARTING status) belong to every run.
  if (s.run_id != run_id_ && s.run_id != 0) {
    ++other_runs_;
    return;
  }
  if (run_id_ == 0) return;  // following RunControl, and no run announced yet
  if (s.topic->stamp_offset >= 0) clock_ns_ = std::max(clock_ns_, s.stamp_ns);
  ++samples_;
  sink_.OnSample(s, static_cast<std::uint64_t>(std::max<std::int64_t>(
                        s.topic->stamp_offset >= 0 ? s.stamp_ns : clock_ns_, 0)));
  FeedView(s);
}

void RunObserver::OnRunControl(const dds::TapSample& s) {
  RunOrder order;
  if (dds::FromIdl(*static_cast<const shoal_RunControl*>(s.typed), order) !=
      dds::ConvertStatus::kOk)
    return;
  if (order.run_id == run_id_) return;
  // A new run: load the scenario it names (the viewer sees the same files).
  try {
    loaded_ = LoadScenario(order.scenario_path);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(problem_mutex_);
    problem_ = "run " + std::to_string(order.run_id) + ": " + e.what();
    spdlog::error("observer: {}", problem_);
    return;
  }
  run_id_ = order.run_id;
  scenario_ = &*loaded_;
  clock_ns_ = 0;
  model_ = std::make_unique<view::ViewModel>(*scenario_, run_id_, opt_.every_steps);
  sink_.OnRun(run_id_, *scenario_, *model_);
}

// The view model takes domain values: the samples are read here, at the edge.
void RunObserver::FeedView(const dds::TapSample& s) {
  if (!model_) return;
  if (Is(s, dds::kGroundTruthTopic)) {
    const auto& g = *static_cast<const shoal_GroundTruth*>(s.typed);
    std::array<view::VehiclePose, shoal_MAX_VEHICLES> poses;
    const std::size_t n = std::min<std::size_t>(g.vehicles._length, poses.size());
    for (std::size_t i = 0; i < n; ++i) {
      const shoal_VehicleTruth& v = g.vehicles._buffer[i];
      poses[i] = {v.id, v.x, v.y, v.z, v.phi, v.theta, v.psi, v.u, v.v};
    }
    model_->OnTruth(g.step, g.stamp_ns, std::span(poses.data(), n), view_sink_);
  } else if (Is(s, dds::kDroneTelemetryTopic)) {
    const auto& t = *static_cast<const shoal_DroneTelemetry*>(s.typed);
    model_->OnTelemetry(
        {t.drone_id, t.step, t.stamp_ns, t.mode, t.delta[0], t.delta[1], t.formation_scale},
        view_sink_);
  } else if (Is(s, dds::kDroneStatusTopic)) {
    DroneStatusReport r;
    if (dds::FromIdl(*static_cast<const shoal_DroneStatus*>(s.typed), r) == dds::ConvertStatus::kOk)
      model_->OnDroneStatus(r.drone_id, r.state, r.detail, s.stamp_ns, view_sink_);
  } else if (Is(s, dds::kPlantStatusTopic)) {
    PlantStatusReport r;
    if (dds::FromIdl(*static_cast<const shoal_PlantStatus*>(s.typed), r) == dds::ConvertStatus::kOk)
      model_->OnPlantStatus(r, view_sink_);
  } else if (Is(s, dds::kRunControlTopic)) {
    RunOrder r;
    if (dds::FromIdl(*static_cast<const shoal_RunControl*>(s.typed), r) == dds::ConvertStatus::kOk)
      model_->OnRunCommand(r.command, view_sink_);
  }
}

}  // namespace shoal::record
