// SPDX-License-Identifier: Apache-2.0
#pragma once
// A scenario: everything one run needs, loaded from a YAML file
// (deploy/scenarios/*.yaml) and validated once. docs/scenarios.md explains
// the sections; docs/scenario-reference.md lists every key (generated).

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "channel/channel.hpp"
#include "control/formation.hpp"
#include "control/heave.hpp"
#include "control/params.hpp"
#include "control/shapes.hpp"
#include "model/bluerov2.hpp"
#include "model/types.hpp"
#include "model/vehicle_model.hpp"

namespace shoal {

/// A scenario file that cannot be used. what() names the file, the line and
/// the field: "paper.yaml:12: vehicles[1].initial: expected 3 numbers".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ClockMode { kLockstep, kRealtime };

struct RatesSpec {
  double control_hz = 100.0;          ///< controller rate
  double camera_hz = 20.0;            ///< neighbour observations
  double integration_step_s = 0.001;  ///< plant RK4 step; must divide the control period
  double acoustic_hz = 2.0;           ///< leader's formation messages
};

struct VehicleSpec {
  int id = 0;
  bool leader = false;
  Vector3d initial = Vector3d::Zero();     ///< eta(0) = (x, y, psi), NED (m, m, rad)
  Vector3d initial_nu = Vector3d::Zero();  ///< nu(0) (m/s, m/s, rad/s)
  Vector2d offset = Vector2d::Zero();      ///< formation offset delta_i, NED (m)
  /// 6-DOF only: depth at t = 0 and the depth offset δz_i, NED z (m, down);
  /// `offset: [x, y, z]` gives the latter.
  double initial_depth = 0.0;
  double depth_offset = 0.0;
};

struct GraphSpec {
  std::vector<int> reference;              ///< vehicles with a_iL = 1
  std::map<int, std::vector<int>> senses;  ///< i -> the j with a_ij = 1
};

struct ReferenceSpec {
  std::vector<Vector2d> waypoints;  ///< NED (m), at least 2
  double speed_mps = 0.2;
  double corner_radius_m = 2.0;  ///< corners are rounded by circular arcs
  /// Depth of the reference (6-DOF only): depth_m, then depth_changes.
  DepthProfile depth;
};

/// A circular obstacle; a moving one drifts at a constant velocity.
struct ObstacleSpec {
  Vector2d center = Vector2d::Zero();    ///< centre at t = 0, NED (m)
  double radius = 0.25;                  ///< m
  Vector2d velocity = Vector2d::Zero();  ///< NED (m/s); zero for a fixed obstacle
  /// Centre at run time t: center + t·velocity (NED, m).
  Vector2d At(double t_s) const { return center + t_s * velocity; }
  bool moving() const { return velocity.squaredNorm() > 0.0; }
};

/// Straight narrow area: walls parallel to start→end at ±width/2.
struct PassageSpec {
  Vector2d start = Vector2d::Zero();  ///< centre of the entrance, NED (m)
  Vector2d end = Vector2d::Zero();    ///< centre of the exit, NED (m)
  double width = 8.0;                 ///< h (m)
  double delta = 2.0;                 ///< Δ (m)
};

/// One change of the formation's shape (eq. 29): from at_s on, the offsets
/// blend smoothly (control/formation.hpp, FormationSchedule) into `shape` over
/// duration_s; each vehicle takes the slot that minimises the squared
/// distances moved (AssignSlots).
struct FormationChangeSpec {
  double at_s = 0.0;         ///< start of the change, run time (s)
  double duration_s = 20.0;  ///< length of the blend (s)
  ShapeSpec shape;
};

/// The formation's shape when the scenario names one instead of giving each
/// vehicle its offset, and its changes along the mission.
struct FormationShapeSpec {
  bool has_shape = false;  ///< formation.shape given: it sets every vehicles[].offset
  ShapeSpec shape;         ///< the leader takes slot 0, the others follow in listed order
  std::vector<FormationChangeSpec> changes;
};

struct CameraSpec {
  double range_m = 40.0;       ///< neighbours farther than this are not seen
  double fov_deg = 360.0;      ///< full horizontal field of view, centred on the bow
  double noise_pos_m = 0.0;    ///< std. dev. of relative position noise, per axis
  double noise_psi_rad = 0.0;  ///< std. dev. of relative heading noise
  double noise_vel_mps = 0.0;  ///< std. dev. of relative velocity noise, per axis
};

struct SensorSpec {
  CameraSpec camera;
  double sonar_range_m = 30.0;    ///< obstacles farther than this are not reported
  double passage_range_m = 30.0;  ///< passages farther ahead than this are not reported
};

/// What the links between the world and the drones do (common/channel):
/// neighbour observations (camera; its update rate is rates.camera_hz), the
/// drone's own-state sensors (compass, DVL/IMU) — a separate, explicit setting
/// because the control law tolerates far less delay there (docs/architecture.md,
/// "Rates") — and the acoustic messages between drones. The links are
/// transparent by default; acoustic messages always take their propagation
/// time at the speed of sound.
struct ChannelSpec {
  channel::LinkSpec camera;        ///< per observer and neighbour
  channel::LinkSpec own_state;     ///< per drone
  channel::AcousticSpec acoustic;  ///< per sender and receiver
};

/// How a drone uses neighbour observations between frames.
enum class NeighbourPrediction {
  kConstantVelocity,  ///< predicted forward by its age, own motion compensated (default)
  kHold,              ///< the last observation as it was taken
};

struct OnboardSpec {
  NeighbourPrediction neighbour_prediction = NeighbourPrediction::kConstantVelocity;
  /// Own heading and velocity predicted over their sensor delay with the
  /// on-board model and the commands sent (own_state_prediction: model, the
  /// default), or used as delivered (none).
  bool predict_own_state = true;
  double max_observation_age_s = 1.0;  ///< older observations are not used
};

/// What the swarm does when a process dies or its data goes bad
/// (docs/faults.md). Detection itself is DDS liveliness, a process
/// option (--lease-ms): it must be fixed before a run is known.
struct FaultSpec {
  /// A drone whose own-state data is older than this many control periods
  /// commands zero thrust and reports STALE until fresh data returns.
  double stale_after_periods = 3.0;
  /// Who takes over the reference, in order, when the leader is lost.
  std::vector<int> leader_successors;
  enum class SupervisorLoss {
    kContinue,  ///< the mission goes on; a new supervisor may attach and record
    kHold,      ///< the leader holds the reference where it is until a supervisor is back
  };
  SupervisorLoss on_supervisor_loss = SupervisorLoss::kContinue;
  /// Whether the supervisor arms a drone that rejoined a run in progress once
  /// it reports fresh data (true), or leaves it disarmed (false).
  bool rearm = true;
  /// Fresh measurements a rejoining drone needs, in run seconds, before it
  /// reports itself ready to be armed.
  double rearm_fresh_s = 0.5;
};

struct DisturbanceSpec {
  bool paper_eq33 = true;               ///< f_i and w_i of eq. 33
  Vector2d current = Vector2d::Zero();  ///< constant current, NED (m/s)
};

/// The 6-DOF vehicle's own autopilot (as ArduSub's stabilise mode on a
/// BlueROV2): roll and pitch are not part of the formation law, but left
/// alone they do not stay level. With the centre of buoyancy only 1 cm above
/// the centre of gravity the restoring moment is W·BG ≈ 1.3 N·m/rad, while
/// the Munk moment of combined surge and heave (added masses 6.4 vs 18.7 kg)
/// reaches a few N·m: 20 N of surge with 10 N of heave pitches the vehicle
/// 0.49 rad, and the heave force then no longer points up. The autopilot adds
///   K = −k_angle·φ − k_rate·p,   M = −k_angle·θ − k_rate·q
/// to the drone's command before the thrust allocation, every integration step.
struct AttitudeSpec {
  bool hold_level = true;  ///< false: roll and pitch fully passive (restoring moment only)
  double k_angle = 40.0;   ///< N·m/rad
  double k_rate = 8.0;     ///< N·m·s/rad
};

struct Scenario {
  std::string name;
  std::string source;  ///< file it was loaded from
  std::uint64_t seed = 1;
  double duration_s = 220.0;
  ClockMode clock = ClockMode::kLockstep;
  RatesSpec rates;
  /// "bluerov1-3dof" (the paper's model, eq. 31) or "bluerov2-heavy-6dof"
  /// (model/bluerov2.hpp: depth, roll and pitch, eight thrusters).
  std::string model = "bluerov1-3dof";
  bool six_dof() const { return model == "bluerov2-heavy-6dof"; }
  VehicleParams vehicle;    ///< shared by every vehicle (eq. 31, limits); 3-DOF
  Bluerov2Params vehicle6;  ///< shared by every vehicle; 6-DOF ([von Benzon 2022])
  AttitudeSpec attitude;    ///< 6-DOF only
  std::vector<VehicleSpec> vehicles;
  GraphSpec graph;
  ReferenceSpec reference;
  ControllerParams controller;
  CollisionAvoidanceParams collision_avoidance;
  std::vector<ObstacleSpec> obstacles;
  ObstacleAvoidanceParams obstacle_avoidance;
  ObstacleRepulsionParams obstacle_repulsion;
  std::vector<PassageSpec> passages;
  FormationParams formation;
  FormationShapeSpec formation_shape;
  /// δ(t) for every vehicle, by index in `vehicles` (built at load: the
  /// vehicles' offsets, then formation_shape.changes).
  FormationSchedule schedule;
  DisturbanceSpec disturbance;
  SensorSpec sensors;
  ChannelSpec channel;
  OnboardSpec onboard;
  FaultSpec faults;

  const VehicleSpec& Vehicle(int id) const;  ///< throws std::out_of_range for an unknown id
  int LeaderId() const;
  std::vector<int> Senses(int id) const;  ///< empty when the drone senses nobody
  bool SensesReference(int id) const;
  double ControlPeriod() const { return 1.0 / rates.control_hz; }
  std::uint64_t Steps() const;  ///< control steps in duration_s
};

/// The vehicles not in `lost` that can no longer reach the reference once the
/// vehicles in `lost` are gone (their links cut) and the active leader (see
/// ActiveLeader) senses it; ascending. Every live vehicle when no leader is left.
std::vector<int> CutOffFromReference(const Scenario& s, const std::vector<int>& lost);

/// A vehicle whose loss alone would cut others off from the reference.
struct SinglePointOfFailure {
  int lost = 0;
  std::vector<int> cut_off;  ///< ascending
};

/// The sensing graph's single points of failure, by vehicle id (the leader
/// is one unless faults.leader_successors can take over): a weakly connected
/// graph, valid but fragile.
std::vector<SinglePointOfFailure> SinglePointsOfFailure(const Scenario& s);

/// Loads and validates a scenario file. Throws ScenarioError naming the file,
/// the line and the field for: a missing file, YAML syntax errors, unknown
/// keys, wrong types, non-finite or out-of-range numbers, d_in >= d_out,
/// duplicate or unknown vehicle ids, no or several leaders, a sensing graph in
/// which some vehicle cannot reach the reference (the message names it), a
/// control period that is not a multiple of the integration step, …
Scenario LoadScenario(const std::string& path);

/// Same as LoadScenario from text; `origin` names the source in messages.
Scenario ParseScenario(const std::string& yaml_text, const std::string& origin);

/// Every key a scenario file may hold, with its type, default, range, unit
/// and description, as Markdown: docs/scenario-reference.md, printed from the
/// loader's own tables (common/scenario/scenario_schema.cpp).
std::string ScenarioReferenceMarkdown();

}  // namespace shoal
