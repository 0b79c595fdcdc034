// SPDX-License-Identifier: Apache-2.0
#pragma once
// Run metrics of summary.json (docs/outputs.md), computed step by step from the
// ground truth and each drone's telemetry. Shared by the in-process harness
// and `shoal-supervisor`, so both report the same numbers.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/types.hpp"
#include "scenario/scenario.hpp"

namespace shoal {

/// What the metrics need of one drone at one step.
struct DroneSample {
  int id = 0;
  Vector3d eta = Vector3d::Zero();
  Vector3d nu = Vector3d::Zero();
  double z = 0.0;  ///< depth (m; 6-DOF, else 0): distances are 3-D
  Vector3d tau_cmd = Vector3d::Zero();
  /// What the thrusters delivered of tau_cmd (the plant's saturation or
  /// allocation): an axis whose delivered force falls short of its command
  /// sits at its limit.
  Vector3d tau_applied = Vector3d::Zero();
  double e_psi = 0.0;  ///< heading part of the consensus error e_i (rad)
  double c = 0, w_norm = 0, s = 0;
  double formation_scale = 1.0;
  bool detour_active = false;
  bool valid = true;  ///< telemetry of this drone was received for this step
};

struct MetricsOptions {
  double convergence_tolerance_m = 0.5;  ///< |d_ij − desired| for "converged"
  double wall_thickness_m = 5.0;         ///< passage walls are solid this far out
  double settle_after_change_s = 10.0;   ///< skip this long after a shape change
  double collision_distance_m = 0.5;     ///< the vehicles' size (length 0.483 m)
  /// Peak forces are also reported after this time: the initial convergence
  /// (about 30 s on the paper mission), when sway is at its limit.
  double transient_s = 30.0;
  /// The run has diverged (and should stop) when some pair is this far from
  /// its desired distance, a vehicle is faster than max_speed_mps, or a state
  /// is not finite. 30 m is three times the formation's side; the vehicles'
  /// top speed is about 1.5 m/s.
  double divergence_error_m = 30.0;
  double max_speed_mps = 5.0;
  /// An unstable yaw loop does not blow up: with the thrust limits it turns
  /// into a limit cycle, the yaw moment banging from one limit to the other
  /// while the pair distances (rotation invariant) hardly notice. It is
  /// marked (summary.json's "unstable"; the run goes on, its result is
  /// failed) when, over a window of unstable_window_s, a drone's yaw axis is
  /// saturated for at least unstable_saturation of the samples and the
  /// saturated moment changes sign at least unstable_reversals_per_s times a
  /// second (3 times in a window). Measured here: in the shipped scenarios
  /// no drone's yaw is ever at its limit (0 % in every window); a 20 ms
  /// own-state delay sits at the limit 85 % of the first window and reverses
  /// 17 times a second; neighbour images held as taken (hold) 50–91 %, at
  /// 12 reversals a second with fresh images down to 0.8 a second with
  /// 0.5 s old ones (the cycle slows with the delay). A manoeuvre at the limit
  /// (a hard turn) holds one sign: no reversals.
  double unstable_window_s = 5.0;
  double unstable_saturation = 0.5;
  double unstable_reversals_per_s = 0.6;
};

class RunMetrics {
 public:
  RunMetrics(const Scenario& s, MetricsOptions opt = {});

  /// One step: samples in scenario vehicle order (index k = vehicles[k]).
  /// formation_scale is taken from the leader's sample.
  void Add(double t_s, const std::vector<DroneSample>& samples);
  void AddMiss(long count = 1) { misses_ += count; }
  void AddFailsafe(int count = 1) { failsafes_ += count; }
  void SetLatency(double p50_us, double p99_us, double max_us, long samples);

  /// The summary object (the names of docs/outputs.md); wall_time_s is given by the caller.
  nlohmann::json Summary(double wall_time_s) const;

  double min_pair_distance() const { return min_pair_; }
  double min_obstacle_distance() const { return min_obstacle_; }
  double converged_time() const;
  int collisions() const { return collisions_; }
  /// Why the run diverged ("" while it has not), and when.
  const std::string& divergence() const { return divergence_; }
  double divergence_time() const { return divergence_t_; }
  /// Why a drone's yaw loop is unstable ("" while none is), from when.
  const std::string& unstable() const { return unstable_; }
  double unstable_time() const { return unstable_t_; }
  /// Whether the closest pair of reporting drones came within d_in (times the
  /// formation scale, as the avoidance band shrinks with it); see Summary's
  /// min_pair_below_d_in.
  bool below_d_in() const { return below_d_in_.margin_m < 0.0; }
  /// One line that says which pair came within d_in, how close and when.
  std::string below_d_in_reason() const;

 private:
  void Diverge(double t, const std::string& why);
  // Pair-distance error after the transient, outside shape changes, whether
  // or not the formation ever converged (for comparing degraded runs).
  double tail_sum_sq_ = 0.0, tail_max_ = 0.0;
  long tail_n_ = 0;
  std::string divergence_;
  double divergence_t_ = -1.0;
  std::string unstable_;
  double unstable_t_ = -1.0;
  int unstable_id_ = 0;

  struct PairTrack {
    int i, j;
    int a, b;  // indices in the scenario's vehicles
    double passage_min = 1e300, passage_max = -1e300;
    bool in_collision = false;
  };
  /// Attitude and actuator figures of one drone over one second of the run
  /// (bins, so the figures can be taken from the convergence time on, known
  /// only at the end).
  struct AttitudeBin {
    double e_psi_sq = 0.0, r_sq = 0.0;
    Vector3d saturated = Vector3d::Zero();  // samples with the axis at its limit
    long n = 0;
  };
  /// The instability detector's window of one drone.
  struct YawWindow {
    double start_s = 0.0;
    long n = 0, saturated = 0, reversals = 0;
    int last_sign = 0;  // sign of the last saturated yaw moment
  };
  struct DroneStats {
    int id = 0;
    std::vector<AttitudeBin> bins;
    YawWindow yaw;
    double c = 0, w = 0, s = 0;
    double c_max = 0, w_max = 0, s_max = 0;
    Vector3d peak = Vector3d::Zero(), peak_after = Vector3d::Zero();
  };
  /// One step's formation error over the pairs whose both drones report.
  struct PairErrors {
    double max_m = 0.0;      // largest |d_ij − desired| (m)
    double sum_sq_m2 = 0.0;  // sum of the squared errors (m²)
    long judged = 0;         // pairs judged
  };
  /// The worst drone's attitude figures (Summary).
  struct WorstAttitude {
    double heading_deg = 0.0, yaw_rate_radps = 0.0, saturated = 0.0;
    bool any = false;  // some drone had attitude samples
  };

  // The steps of Add and their parts, in the order Add takes them (what each
  // measures, in which units: metrics.cpp).
  void CheckStates(double t, const std::vector<DroneSample>& x);
  double TrackScale(double t, const std::vector<DroneSample>& x, int leader);
  bool Steady(double t) const;
  PairErrors AddPairs(double t, const std::vector<DroneSample>& x, double scale);
  void TrackClosestPair(double t, const PairTrack& pt, double d);
  void CountCollision(PairTrack& pt, double d);
  void AddPairError(double t, const PairTrack& pt, double d, double scale, PairErrors& e);
  void TrackPassageSpread(PairTrack& pt, double d, const DroneSample& a,
                          const DroneSample& b) const;
  void AddTailError(double t, bool steady, const PairErrors& e);
  void JudgeShapeChange(double t, bool steady, const PairErrors& e);
  void TrackConvergence(double t, bool steady, const PairErrors& e);
  void TrackObstacleClearance(double t, const DroneSample& d);
  void TrackWallClearance(double t, const DroneSample& d);
  void AddDroneFigures(double t, const DroneSample& d, DroneStats& st);
  void AddAttitude(double t, const DroneSample& d, DroneStats& st);
  void TrackDetour(double t, const DroneSample& leader);

  // The parts of Summary, in the order it fills them in.
  void PutRun(nlohmann::json& j, double wall_time_s) const;
  void PutClosestApproaches(nlohmann::json& j) const;
  void PutPairError(nlohmann::json& j) const;
  void PutEnd(nlohmann::json& j) const;
  void PutWallClearance(nlohmann::json& j) const;
  void PutConvergence(nlohmann::json& j, double tc) const;
  void PutPassageSpread(nlohmann::json& j) const;
  nlohmann::json ShapeChanges() const;
  void PutDrones(nlohmann::json& j, double tc) const;
  static AttitudeBin BinsFrom(const DroneStats& d, double from_s);
  static nlohmann::json AttitudeJson(const AttitudeBin& sum, WorstAttitude& worst);

  Scenario s_;
  MetricsOptions opt_;
  std::vector<PairTrack> pairs_;
  std::vector<DroneStats> drones_;
  double t_last_ = 0;
  long steps_ = 0;
  double min_pair_ = 1e300, min_pair_t_ = 0;
  int min_i_ = 0, min_j_ = 0;
  double min_obstacle_ = 1e300, min_obstacle_t_ = 0;
  int min_obstacle_id_ = 0;
  int collisions_ = 0;
  long misses_ = 0;
  int failsafes_ = 0;
  double last_scale_ = 1.0, last_change_t_ = -1e300;
  // Shape changes (formation.changes): per change, the first sample from
  // which the formation stayed within tolerance until the next change.
  struct ChangeTrack {
    double at_s = 0, end_s = 0;
    std::string shape;
    double good_since_t = -1.0;
    double max_error_m = 0.0;  // largest pair error once settled, until the next change
    bool judged = false;
  };
  std::vector<ChangeTrack> changes_;
  // Convergence: time after the last violation while the shape was steady.
  double last_violation_t_ = 0.0;
  double good_since_t_ = -1.0;  // first steady, in-tolerance sample after the last violation
  bool any_steady_sample_ = false;
  double min_wall_ = 1e300, min_wall_t_ = 0;
  int min_wall_id_ = 0;
  std::vector<std::pair<double, double>>
      steady_errors_;  // (t, max |err|), for rms after convergence
  bool has_latency_ = false;
  double lat_p50_ = 0, lat_p99_ = 0, lat_max_ = 0;
  long lat_n_ = 0;
  double detour_start_ = -1, detour_end_ = -1;
  // Closest approach of two reporting drones relative to the avoidance band.
  struct BelowDin {
    double margin_m = 1e300;  // d − d_in·scale at its smallest
    double distance_m = 0.0, d_in_m = 0.0, t_s = 0.0;
    int i = 0, j = 0;
  } below_d_in_;
};

}  // namespace shoal
