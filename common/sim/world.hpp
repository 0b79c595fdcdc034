// SPDX-License-Identifier: Apache-2.0
#pragma once
// The simulated world the plant owns: the true state of every vehicle, the
// water, the obstacles and passages, the sensors that turn truth into each
// drone's local Measurement, and the acoustic relay. Used by `shoal-plant`
// and by the in-process harness, so both run exactly the same numbers.

#include <cstdint>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

#include "channel/channel.hpp"
#include "control/measurement.hpp"
#include "control/reference_path.hpp"
#include "model/bluerov2.hpp"
#include "model/vehicle_model.hpp"
#include "scenario/scenario.hpp"

namespace shoal {

struct VehicleTruth {
  int id = 0;
  VehicleState state;
  Vector3d tau_cmd = Vector3d::Zero();      ///< last command received (ZOH)
  Vector3d tau_applied = Vector3d::Zero();  ///< after saturation (X, Y, N)
  /// 6-DOF only: the heave command Z and what the thrusters deliver of it
  /// (N), and the whole applied generalised force (X, Y, Z, K, M, N).
  double tau_cmd_z = 0.0;
  double tau_applied_z = 0.0;
  Vector6d tau6_applied = Vector6d::Zero();
};

/// Depth rate ż (NED, m/s) of a 6-DOF state: row 3 of J(η)·ν.
double DepthRate(const VehicleState& s);

/// Radius of a vehicle's hull as the sonar reports a lost one (m): the
/// BlueROV's half-length, rounded up.
inline constexpr double kHullRadiusM = 0.3;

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
  /// body velocity as its own-state sensors last delivered them (own_state
  /// channel; fresh by default); the camera observations that arrive by now
  /// (taken on camera steps of every vehicle in range and field of view,
  /// graph neighbour or not, the nearest kMaxNeighbours when more; relative,
  /// body frame, with noise, stamped with the time they were taken, then
  /// through the camera channel); sonar contacts in range: obstacles, and as
  /// hulls the vehicles the camera does not see and the lost ones; the
  /// passage ahead; the leader also its fix and the reference; acoustic
  /// messages due for it. Deterministic for a seed.
  /// Call once per vehicle per step, in index order.
  void Measure(int index, Measurement& out);

  /// Marks vehicle `index` lost (its process is gone) or back. Every
  /// measurement then lists the lost vehicles (the acoustic network's
  /// roster), and when the leader is lost its first live successor
  /// (faults.leader_successors) receives the fix and the reference.
  void SetLost(int index, bool lost);
  bool lost(int index) const { return lost_[index]; }
  /// Id of the vehicle leading now; 0 when the leader and every successor are lost.
  int active_leader() const { return active_leader_; }

  /// Latest command of a vehicle (zero-order hold until the next one). A
  /// non-finite command is treated as zero thrust (returns false). The 3-DOF
  /// model clamps each axis to tau_max; the 6-DOF model allocates
  /// (X, Y, tau_z, 0, 0, N) to its eight thrusters (ThrusterAllocation: roll
  /// and pitch are not commanded) and applies what they deliver. tau_z is
  /// ignored by the 3-DOF model.
  bool SetCommand(int index, const Vector3d& tau_cmd, double tau_z = 0.0);

  /// Sends an acoustic message from vehicle `index` to every other vehicle
  /// within acoustic range, through the acoustic channel (propagation at the
  /// speed of sound, air time, loss, jitter); each copy is delivered with the
  /// first measurement at or after its arrival.
  void SendAcoustic(int index, const AcousticMessage& msg);

  /// Integrates every vehicle over one control period (substeps of RK4 at the
  /// integration step), then advances the step counter.
  void Advance();

  bool IsCameraStep() const { return step_ % camera_every_ == 0; }

  /// What each kind of link did so far, summed over its links.
  struct ChannelStats {
    channel::LinkStats camera, own_state, acoustic;
    std::uint64_t acoustic_out_of_range = 0;
  };
  ChannelStats channel_stats() const;

 private:
  template <typename T>
  struct Pending {
    double at = 0.0;        // delivery time (s)
    std::uint64_t seq = 0;  // order of production, for a stable delivery order
    T value;
  };
  struct OwnSample {
    double psi = 0.0;
    Vector3d nu = Vector3d::Zero();
    double taken_s = 0.0;                  // when the sensors took it (run clock)
    double depth = 0.0, depth_rate = 0.0;  // pressure sensor (6-DOF)
  };
  /// A sensor's time stamp of run time t: integer nanoseconds, as on the wire.
  static double SensorStamp(double t);
  /// True when vehicle j is in vehicle i's camera range and field of view;
  /// rel_b is then j's position relative to i in i's body frame (m).
  bool InCameraView(int i, int j, Vector2d& rel_b) const;
  // The sensors of Measure, one function each, called in this order.
  void MeasureOwnState(int i, Measurement& m);     ///< compass, DVL/IMU, pressure: newest delivered
  void ObserveVehicles(int i, Measurement& m);     ///< camera: images taken now, images due now
  void SenseContacts(int i, Measurement& m);       ///< sonar: obstacles and hulls in range
  void SensePassage(int i, Measurement& m) const;  ///< the passage ahead
  void ListLost(Measurement& m) const;             ///< the acoustic network's lost roster
  void LeaderFix(int i, Measurement& m) const;     ///< fix and reference, for the one leading
  void DeliverAcoustic(int i, Measurement& m);     ///< acoustic messages due now
  // The camera's steps (ObserveVehicles).
  /// Fills in_view_ with the vehicles an image taken now holds (graph
  /// neighbours first, then the nearest; at most kMaxNeighbours), in index
  /// order; returns how many.
  int VehiclesInImage(int i);
  /// Takes vehicle i's image now and offers each observation to its link.
  void TakeImages(int i);
  /// What i's image shows of j: pose and velocity relative to i in i's body
  /// frame (m, rad, m/s, rad/s) with the camera's noise, depth difference
  /// and its rate (m, m/s; 6-DOF); rt = Rot2(ψ_i)ᵀ, v_i = i's NED velocity
  /// (m/s); stamped `stamp` (s).
  NeighbourObservation ImageOf(int i, int j, const Matrix2d& rt, const Vector2d& v_i, double stamp);
  /// Hands vehicle i the images due now, the newest of each vehicle.
  void DeliverImages(int i, Measurement& m);

  Scenario s_;
  VehicleModel model_;
  std::optional<Bluerov2Model> model6_;  // 6-DOF scenarios
  std::optional<ThrusterAllocation> alloc6_;
  ReferencePath path_;
  std::vector<VehicleTruth> truth_;
  std::vector<bool> has_fix_;
  std::vector<bool> lost_;
  std::vector<int> lost_ids_;  // ascending
  int active_leader_ = 0;
  // Channels (common/channel): one link per observer and neighbour, per
  // drone's own-state sensors, per acoustic sender and receiver; what is on
  // its way waits in a per-receiver queue.
  std::vector<std::vector<channel::Link>> camera_links_;    // [i][j]: i observes j
  std::vector<channel::Link> own_links_;                    // [i]
  std::vector<std::vector<channel::Link>> acoustic_links_;  // [from][to]
  std::vector<std::vector<Pending<NeighbourObservation>>> camera_queue_;
  std::vector<std::vector<Pending<OwnSample>>> own_queue_;
  std::vector<OwnSample> own_latest_;  // the own state the drone's sensors last delivered
  // One image's vehicles in view: (graph neighbour first: 0, else 1; range;
  // index). Sized once, so an image never allocates.
  std::vector<std::tuple<int, double, int>> in_view_;
  std::vector<std::vector<bool>> senses_;  // [i][j]: i senses j (graph.senses)
  std::vector<std::vector<Pending<AcousticMessage>>> inbox_;
  std::uint64_t seq_ = 0;
  std::uint64_t acoustic_out_of_range_ = 0;
  std::uint64_t step_ = 0;
  double period_;
  int substeps_;
  std::uint64_t camera_every_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Distance of a point from a passage's walls: inside when its projection on
/// the axis lies in [0, length] and |lateral offset| ≤ width/2.
bool InsidePassage(const PassageSpec& p, const Vector2d& point);

}  // namespace shoal
