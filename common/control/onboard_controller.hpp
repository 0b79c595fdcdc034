// SPDX-License-Identifier: Apache-2.0
#pragma once
// One drone's on-board logic around the DANNC law: tracking of neighbour
// observations between camera frames, the formation scale (eq. 29–30) shared
// by the leader over the acoustic channel, the leader's reference with the
// obstacle detour (Algorithm 1), and the control step (eq. 28). This is what
// `shoal-drone` runs; it sees only its own Measurement.

#include <array>
#include <optional>
#include <vector>

#include "control/dannc_controller.hpp"
#include "control/formation.hpp"
#include "control/heave.hpp"
#include "control/measurement.hpp"
#include "control/obstacle_detour.hpp"
#include "control/own_state_predictor.hpp"
#include "control/reference_path.hpp"

namespace shoal {

struct FormationMember {
  int id = 0;
  Vector2d offset = Vector2d::Zero();  ///< nominal δ, NED (m)
  double depth_offset = 0.0;           ///< δz, NED z (m, positive down; 6-DOF only)
};

/// Depth control of a 6-DOF vehicle (control/heave.hpp); off in 3 DOF.
struct HeaveConfig {
  bool enabled = false;
  double mass_z = 32.18;        ///< m + Z_ẇ (kg), for the gains
  double net_weight_n = 0.98;   ///< W − B (N), fed forward
  double q_z = 1.0, q_w = 1.0;  ///< Q of the vertical Riccati design
  DepthProfile depth;           ///< the reference's depth (the leader's plan)
};

struct OnboardConfig {
  int id = 0;
  bool leader = false;
  int leader_id = 0;
  /// Who takes over the reference, in order, when the leader is lost
  /// (faults.leader_successors); a successor needs the mission plan.
  std::vector<int> successors;
  std::vector<int> senses;                 ///< the j with a_ij = 1
  bool senses_reference = false;           ///< a_iL = 1
  std::vector<FormationMember> formation;  ///< every vehicle's nominal offset
  /// δ(t) of every member, by its index in `formation` (eq. 29: shape
  /// changes along the mission). Empty: the members' offsets, fixed.
  FormationSchedule schedule;

  ControllerParams controller;
  CollisionAvoidanceParams collision_avoidance;
  ObstacleAvoidanceParams obstacle_avoidance;
  ObstacleRepulsionParams obstacle_repulsion;
  FormationParams formation_params;
  Vector3d mass_diag{12.81, 20.01, 0.12};  ///< for the Riccati gains
  HeaveConfig heave;

  double control_period_s = 0.01;
  double acoustic_period_s = 0.5;      ///< leader's formation broadcasts
  double max_observation_age_s = 1.0;  ///< older neighbour observations are dropped
  /// Own-state data older than this (s) is stale: zero thrust, adaptive laws
  /// frozen, until fresh data returns (faults.stale_after_periods periods).
  double stale_after_s = 0.03;
  /// Between frames, predict each neighbour forward by its observation's age
  /// at constant velocity, compensating the drone's own motion since (true),
  /// or use the last observation as it was taken (false: the naive hold).
  bool predict_neighbours = true;
  /// Predict the own heading and velocity from the time the sensors took
  /// them to the control instant, with `own_model` and the commands already
  /// sent (control/own_state_predictor.hpp); false: use them as delivered.
  /// A no-op while own-state data is fresh (age 0).
  bool predict_own_state = true;
  OwnModel own_model;

  /// Mission plan of the leader and its successors (the reference when the
  /// plant gives none, and the detour look-ahead).
  std::vector<Vector2d> waypoints;
  double speed_mps = 0.2;
  double corner_radius_m = 2.0;

  void Validate() const;  ///< throws std::invalid_argument
};

/// Mode bits reported in telemetry.
enum ModeBits : int {
  kModeNominal = 0,
  kModeDetour = 1 << 0,        ///< the leader's reference is on a detour
  kModeShrunk = 1 << 1,        ///< formation scale below 1
  kModeInvalidInput = 1 << 2,  ///< measurement non-finite: zero thrust
  kModeNoNeighbour = 1 << 3,   ///< a follower sees none of its neighbours
  kModeStale = 1 << 4,         ///< own-state data too old: zero thrust, laws frozen
  kModeHoldStation = 1 << 5,   ///< no fresh neighbour: holding station on the last estimates
  kModeHoldReference =
      1 << 6,               ///< leading, the reference held in place (supervisor lost, policy hold)
  kModeSuccessor = 1 << 7,  ///< leading in place of the lost leader
  // 1 << 8 is the recording's "no telemetry" mark (sim/telemetry.hpp).
  kModeDisarmed = 1 << 9,  ///< set by shoal-drone: disarmed, zero thrust
};

struct OnboardOutput {
  Vector3d tau = Vector3d::Zero();  ///< command, body frame, before saturation
  double tau_z = 0.0;               ///< heave command Z, body frame (N; 6-DOF only)
  double e_z = 0.0;                 ///< vertical consensus error (m; 6-DOF only)
  ControlTerms terms;
  bool send_acoustic = false;
  AcousticMessage acoustic;
  double formation_scale = 1.0;
  /// δ_i(t), the own desired formation offset this step's e_i is measured
  /// against (eq. 12, 29): the own slot of the formation schedule at the
  /// step's time, times `formation_scale`. NED world frame, x north, y east
  /// (m), the frame of the recorded positions. Once in formation p_i − δ_i is
  /// the same for every drone: the reference's position, which the leader
  /// tracks.
  Vector2d delta = Vector2d::Zero();
  /// δz_i, the own depth offset the vertical error e_z is measured against
  /// (m, NED z, positive down): the scenario's offset, not scaled (the heave
  /// law keeps depth offsets through a passage); 0 without depth control.
  double delta_z = 0.0;
  bool detour_active = false;
  int mode = kModeNominal;
  double oldest_observation_age_s = 0.0;  ///< of the neighbour observations in use
  int neighbours_used = 0;
  int active_leader = 0;       ///< who leads now, as this drone knows it (0: nobody left)
  double own_age_s = 0.0;      ///< age of the own-state data used (s)
  bool own_predicted = false;  ///< own heading and velocity predicted to the control instant
};

class OnboardController {
 public:
  explicit OnboardController(const OnboardConfig& config);

  /// One control step on the latest measurement. Never throws or allocates.
  /// The command is remembered as sent, for the own-state prediction.
  void Step(const Measurement& m, OnboardOutput& out);
  /// The shell sent zero thrust instead of the last step's command
  /// (disarmed, failsafe): the own-state prediction must know.
  void WithholdLastCommand() { own_predictor_.Withhold(); }

  const OnboardConfig& config() const { return cfg_; }
  const DanncController& controller() const { return ctrl_; }
  const Detour& detour() const { return detour_; }
  /// Back to the documented start state: c0, Ŵ = 0, S = 0, scale 1, no tracks.
  void Reset();
  /// The adaptive laws back to their start (c0, Ŵ = 0, S = 0), the tracks
  /// kept: a drone armed after a warm-up starts flying from the defaults.
  void ResetAdaptation() { ctrl_.Reset(); }
  /// While leading: hold the reference where it is (true), or go on along
  /// the path from where it was held (false). Takes effect at the next step.
  void HoldReference(bool hold) { hold_requested_ = hold; }

 private:
  /// Own state from own sensors only: heading (compass), velocity and yaw rate
  /// (DVL/IMU), and a dead-reckoned position p_odo = ∫ R(ψ) ν dt whose origin
  /// is arbitrary; only differences over short spans are used.
  struct OwnSample {
    double t = -1.0;
    double psi = 0.0;
    Vector2d p_odo = Vector2d::Zero();
    Vector2d v_n = Vector2d::Zero();
    double r = 0.0;
    double depth = 0.0, depth_rate = 0.0;  // pressure sensor (6-DOF)
  };
  /// A neighbour's state at its last observation, in the odometry frame: the
  /// observation combined with the own state at the image time. Between
  /// frames it is predicted at constant velocity and the own state stays
  /// fresh, so a slow camera delays only the neighbour's part of e_i — never
  /// the drone's own heading or velocity (docs/architecture.md, "Rates").
  struct Track {
    int id = 0;
    int member = -1;  // index in cfg_.formation
    bool valid = false;
    double stamp = 0.0;
    Vector2d q = Vector2d::Zero();    // position, odometry frame (m)
    Vector2d v_n = Vector2d::Zero();  // velocity, NED (m/s)
    double psi = 0.0, r = 0.0;        // heading (rad), yaw rate (rad/s)
    double z = 0.0, z_rate = 0.0;     // depth (m) and its rate (m/s), 6-DOF
    RelativeState held;               // the observation as taken (for the hold mode)
  };
  static constexpr int kOwnHistory = 256;
  /// The own state a step uses: heading ψ (rad, NED) and body velocity
  /// ν = (u, v, r) (m/s, m/s, rad/s) at the control instant, and whether the
  /// data is too old to command with.
  struct OwnNow {
    bool stale = false;
    double psi = 0.0;
    Vector3d nu = Vector3d::Zero();
  };
  /// The own formation target of a step: the scale (eq. 30, rate-limited)
  /// and the own offset δ_i and its rate δ̇_i on the schedule at that scale
  /// (eq. 29; NED, m and m/s).
  struct FormationTarget {
    double scale = 1.0;
    Vector2d delta_i = Vector2d::Zero();
    Vector2d delta_rate_i = Vector2d::Zero();
  };
  /// What a step put into links_ [0, n), heave_links_ [0, n_heave), rel_b_
  /// [0, n_rel) and obstacles_ [0, n_obstacles), and the age of the oldest
  /// neighbour observation among the links (s).
  struct StepLinks {
    int n = 0, n_heave = 0, n_rel = 0, n_obstacles = 0;
    double oldest_age_s = 0.0;
  };

  const OwnSample& OwnAt(double t) const;
  /// The track of vehicle `id`: a graph neighbour's, else one for avoidance
  /// only, made on first sight. nullptr for the own id, or when the table
  /// holds only graph neighbours.
  Track* FindTrack(int id);
  /// Index of a member in cfg_.formation (−1 when unknown).
  int MemberIndex(int id) const;
  /// The step as a pipeline of the phases below, in this order: leadership,
  /// own state, tracks, formation target, links, hold, the DANNC step.
  void Compute(const Measurement& m, OnboardOutput& out);
  /// Who leads, from the lost roster (control/leadership.hpp) into lost_;
  /// true when this drone does.
  bool UpdateLeadership(const Measurement& m, OnboardOutput& out);
  /// Whether vehicle `id` is on this step's lost roster.
  bool IsLost(int id) const;
  /// Own state: stale check, ψ and ν predicted to the control instant
  /// (control/own_state_predictor.hpp), the odometry sample recorded.
  OwnNow UpdateOwnState(const Measurement& m, OnboardOutput& out);
  /// Camera observations into the tracks (every vehicle in view).
  void UpdateTracks(const Measurement& m);
  /// The formation scale (the one leading decides by eq. 30 and broadcasts
  /// it, the others follow) and the own δ_i(t) of eq. 29 at that scale.
  /// psi: own heading at the control instant (rad, NED).
  FormationTarget UpdateFormationTarget(const Measurement& m, bool leads, double psi,
                                        OnboardOutput& out);
  /// The leader's passage decision (eq. 30) into scale_ and scale_command_.
  /// psi: own heading at the control instant (rad, NED).
  void UpdateLeaderFormation(const Measurement& m, double psi);
  /// x_j − x_i (eq. 12) of a track whose last observation is `age` (s) old.
  RelativeState TrackRelative(const Track& tr, double age) const;
  /// Appends one term of eq. 12 (a = 1) to links_ and, with depth control
  /// and `heave` given, its vertical counterpart to heave_links_.
  void AddLink(const RelativeState& rel, const Vector2d& delta_j, const Vector2d& delta_rate_j,
               const HeaveLink* heave, StepLinks& links);
  /// Fresh tracks: every one into rel_b_ (eq. 27), the live graph
  /// neighbours' as terms of eq. 12. psi: own heading (rad, NED).
  void AddNeighbourLinks(const Measurement& m, double scale, double psi, StepLinks& links);
  /// Sonar contacts: live vehicles' hulls join rel_b_ (eq. 27; n_rel grows),
  /// the rest go to obstacles_. Returns the number of obstacles.
  int SortContacts(const Measurement& m, int& n_rel);
  /// A follower without a fresh neighbour: terms of eq. 12 to the last
  /// estimates of the live neighbours, taken as standing still.
  void AddHoldStationLinks(const Measurement& m, double scale, StepLinks& links,
                           OnboardOutput& out);
  /// While leading: holds the path time, or releases it (HoldReference).
  void UpdateReferenceHold(const Measurement& m, OnboardOutput& out);
  /// The reference term of eq. 12 (a_iL = 1) for the drone that senses it.
  void AddReferenceLink(const Measurement& m, bool leads, const OwnNow& own, StepLinks& links);
  /// The reference (the plant's, or the own copy of the path once held) with
  /// the obstacle detour (Algorithm 1); false when there is none.
  bool LeaderReference(const Measurement& m, ReferenceState& ref);
  /// The DANNC law (eq. 28) on the step's links, and the heave force.
  void DanncStep(const Measurement& m, const OwnNow& own, const FormationTarget& target,
                 const StepLinks& links, OnboardOutput& out);

  OnboardConfig cfg_;
  DanncController ctrl_;
  OwnStatePredictor own_predictor_;
  FormationScale scale_;
  std::optional<ReferencePath> path_;
  Detour detour_;
  std::array<Vector2d, kMaxObstacles> handled_{};
  int n_handled_ = 0;
  // tracks_[0, n_graph_): the graph's neighbours (cfg_.senses), in e_i and
  // kept clear of; [n_graph_, n_tracks_): other vehicles in view, kept clear
  // of only (eq. 27).
  std::array<Track, kMaxNeighbours> tracks_{};
  int n_tracks_ = 0;
  int n_graph_ = 0;
  std::array<OwnSample, kOwnHistory> own_{};
  int own_head_ = 0;
  OwnSample now_;
  std::array<ConsensusLink, kMaxNeighbours + 1> links_{};
  std::array<HeaveLink, kMaxNeighbours + 1> heave_links_{};
  HeaveGains heave_gains_;
  std::array<Vector2d, kMaxNeighbours + kMaxObstacles>
      rel_b_{};  // vehicles to keep clear of, body frame
  std::array<ObstacleObservation, kMaxObstacles> obstacles_{};  // sonar contacts that are obstacles
  int self_ = 0;                                                // own index in cfg_.formation
  double last_acoustic_s_ = -1e9;
  double scale_command_ = 1.0;
  double passage_target_ = 1.0;
  double passage_seen_s_ = -1e9;
  // The exit of the passage the leader is in (NED), its axis, and how far
  // past it the leader must be before the formation grows back (m).
  bool has_exit_ = false;
  Vector2d exit_n_ = Vector2d::Zero(), exit_axis_ = Vector2d::UnitX();
  double exit_clear_m_ = 0.0;
  double passage_visible_s_ = -1e9;  // last time any passage was in view
  bool hold_requested_ = false, holding_ = false;
  double hold_path_t_ = 0.0;          // path time at which the reference is held
  double path_time_offset_ = 0.0;     // run time spent holding: path time = t - offset
  std::array<int, kMaxLost> lost_{};  // this step's lost roster [0, n_lost_) (IsLost)
  int n_lost_ = 0;
};

}  // namespace shoal
