// SPDX-License-Identifier: Apache-2.0
#pragma once
// ViewModel: what a person watching a run sees, as JSON messages.
//
// It is fed the run's samples (already converted to domain values at the DDS
// edge) and emits, on the run clock, the messages of the view channels
// (view_channels.hpp): the static scene, a frame every `every_steps` steps
// and whenever a drone's mode changes, the events, and the same picture for
// Foxglove's 3D panel (foxglove.SceneUpdate, foxglove.FrameTransforms).
// Pure: no DDS, no I/O, no clock but the samples' stamps.
//
// Coordinates are NED as everywhere in shoal: x north, y east, z down (m),
// psi clockwise from north (rad).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "sim/run_status.hpp"
#include "view/view_channels.hpp"

namespace shoal::view {

/// A run id as text, as summary.json writes it ("0x" and hex digits): JSON
/// readers in JavaScript would round a 64-bit number.
std::string RunIdText(std::uint64_t run_id);

/// One vehicle's true state (from GroundTruth).
struct VehiclePose {
  int id = 0;
  double x = 0, y = 0, z = 0;          ///< NED position (m)
  double phi = 0, theta = 0, psi = 0;  ///< roll, pitch, heading (rad)
  double u = 0, v = 0;                 ///< body-frame surge and sway velocity (m/s)
};

/// What the view takes of one DroneTelemetry sample.
struct DroneReport {
  int id = 0;
  std::uint64_t step = 0;
  std::int64_t stamp_ns = 0;
  std::int32_t mode = 0;            ///< OnboardController mode bits (kMode*)
  double delta_x = 0, delta_y = 0;  ///< δ_i(t), NED (m)
  double formation_scale = 1.0;
};

/// One message of a view channel, stamped on the run clock.
struct ViewMessage {
  ViewChannel channel;
  std::uint64_t log_time_ns;
  std::string json;
};

class ViewModel {
 public:
  /// `every_steps` > 0: a frame (and a Foxglove scene) every that many steps.
  /// Throws std::invalid_argument for every_steps <= 0.
  ViewModel(const Scenario& scenario, std::uint64_t run_id, int every_steps = 10);

  using Sink = std::function<void(const ViewMessage&)>;

  /// The scene (/shoal/view/scene) as JSON text: sent once, re-sent to late
  /// subscribers.
  const std::string& SceneJson() const noexcept { return scene_json_; }

  /// The run's ground truth at `step`: emits a frame when the step is due.
  void OnTruth(std::uint64_t step, std::int64_t stamp_ns, std::span<const VehiclePose> vehicles,
               const Sink& sink);
  void OnTelemetry(const DroneReport& r, const Sink& sink);
  /// A drone's life-cycle state; `alive` false when its status writer is gone
  /// (the drone is lost). Emits an event when its mode changes.
  void OnDroneStatus(int id, DroneState state, const std::string& detail, std::int64_t stamp_ns,
                     const Sink& sink);
  void OnDroneGone(int id, const Sink& sink);
  void OnPlantStatus(const PlantStatusReport& s, const Sink& sink);
  /// A supervisor's command (CONFIGURE, START, STOP).
  void OnRunCommand(RunCommand command, const Sink& sink);

  /// "armed", "leading", "stale", ... of drone `id` now ("unknown" for an id
  /// not in the scenario).
  std::string ModeOf(int id) const;

 private:
  struct Drone {
    int id = 0;
    std::optional<VehiclePose> pose;
    std::optional<DroneReport> report;
    std::optional<DroneState> state;
    bool gone = false;
    std::string mode;  // as last shown
  };

  Drone* Find(int id);
  const Drone* Find(int id) const;
  int LeaderNow() const;
  std::string ComputeMode(const Drone& d) const;
  void NoteModes(const Sink& sink);
  void Event(int level, const std::string& text, const Sink& sink);
  void EmitFrame(const Sink& sink);
  std::optional<std::pair<double, double>> SlotOf(const Drone& d, const Drone* leader) const;
  std::string FrameJson() const;
  std::string FoxgloveSceneJson() const;
  std::string FoxgloveTfJson() const;

  const Scenario& scenario_;
  std::uint64_t run_id_;
  int every_steps_;
  double d_in_;
  std::string scene_json_;
  std::vector<Drone> drones_;  // in the scenario's order
  std::uint64_t step_ = 0;
  std::int64_t now_ns_ = 0;  // the run clock: the latest stamp seen
  std::string run_state_ = "configuring";
  std::int64_t misses_ = 0, lost_ = 0;
  bool have_truth_ = false;
};

}  // namespace shoal::view
