#pragma once
// The simulated world the plant owns: the true state of every vehicle, the
// water, the obstacles and passages, the sensors that turn truth into each
// drone's local Measurement, and the acoustic relay. Used by `shoal-plant`
// and by the in-process harness, so both run exactly the same numbers.

#include <cstdint>
#include <random>
#include <vector>

#include "control/measurement.hpp"
#include "control/reference_path.hpp"
#include "model/vehicle_model.hpp"
#include "scenario/scenario.hpp"

namespace shoal {

struct VehicleTruth {
  int id = 0;
  VehicleState state;
  Vector3d tau_cmd = Vector3d::Zero();      ///< last command received (ZOH)
  Vector3d tau_applied = Vector3d::Zero();  ///< after saturation
};

class World {
 public:
  /// Throws ScenarioError/std::invalid_argument for an unusable scenario.
  explicit World(const Scenario& s);

  const Scenario& scenario() const { return s_; }
  int size() const { return static_cast<int>(truth_.size()); }
  const std::vector<VehicleTruth>& truth() const { return truth_; }
  /// Index of a vehicle id, or −1 for an unknown id.
  int IndexOf(int id) const;

  std::uint64_t step() const { return step_; }
  double time() const { return static_cast<double>(step_) * period_; }
  double control_period() const { return period_; }
  int substeps() const { return substeps_; }
  const ReferencePath& reference() const { return path_; }

  /// The measurement of vehicle `index` at the current step: own heading and
  /// body velocity; on camera steps the neighbours it senses that are in
  /// range and field of view (relative, body frame, with noise); obstacles in
  /// sonar range; the passage ahead; the leader also its fix and the
  /// reference; acoustic messages due for it. Deterministic for a seed.
  /// Call once per vehicle per step, in index order.
  void Measure(int index, Measurement& out);

  /// Latest command of a vehicle (zero-order hold until the next one). A
  /// non-finite command is treated as zero thrust (returns false).
  bool SetCommand(int index, const Vector3d& tau_cmd);

  /// Queues an acoustic message from vehicle `index` for every other vehicle
  /// within acoustic range; delivered with the next measurements.
  void SendAcoustic(int index, const AcousticMessage& msg);

  /// Integrates every vehicle over one control period (substeps of RK4 at the
  /// integration step), then advances the step counter.
  void Advance();

  bool IsCameraStep() const { return step_ % camera_every_ == 0; }

 private:
  Scenario s_;
  VehicleModel model_;
  ReferencePath path_;
  std::vector<VehicleTruth> truth_;
  std::vector<std::vector<int>> senses_idx_;
  std::vector<bool> has_fix_;
  std::vector<std::vector<AcousticMessage>> inbox_;
  std::uint64_t step_ = 0;
  double period_;
  int substeps_;
  std::uint64_t camera_every_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double acoustic_range_m_ = 1000.0;
};

/// Distance of a point from a passage's walls: inside when its projection on
/// the axis lies in [0, length] and |lateral offset| ≤ width/2.
bool InsidePassage(const PassageSpec& p, const Vector2d& point);

}  // namespace shoal
