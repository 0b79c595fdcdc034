// SPDX-License-Identifier: Apache-2.0
#include "sim/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/world.hpp"

namespace shoal {

RunMetrics::RunMetrics(const Scenario& s, MetricsOptions opt) : s_(s), opt_(opt) {
  for (size_t a = 0; a < s.vehicles.size(); ++a) {
    DroneStats d;
    d.id = s.vehicles[a].id;
    drones_.push_back(d);
    for (size_t b = a + 1; b < s.vehicles.size(); ++b) {
      pairs_.push_back(
          {s.vehicles[a].id, s.vehicles[b].id, static_cast<int>(a), static_cast<int>(b)});
    }
  }
  if (s_.schedule.size() != static_cast<int>(s.vehicles.size())) {
    std::vector<Vector2d> fixed;
    for (const VehicleSpec& v : s.vehicles) fixed.push_back(v.offset);
    s_.schedule = FormationSchedule(std::move(fixed), {});
  }
  for (size_t k = 0; k < s_.schedule.stages().size(); ++k) {
    const FormationStage& st = s_.schedule.stages()[k];
    ChangeTrack c;
    c.at_s = st.at_s;
    c.end_s = st.at_s + st.duration_s;
    c.shape = k < s.formation_shape.changes.size()
                  ? ShapeName(s.formation_shape.changes[k].shape.kind)
                  : "";
    changes_.push_back(c);
  }
}

void RunMetrics::SetLatency(double p50, double p99, double mx, long n) {
  has_latency_ = n > 0;
  lat_p50_ = p50;
  lat_p99_ = p99;
  lat_max_ = mx;
  lat_n_ = n;
}

void RunMetrics::Diverge(double t, const std::string& why) {
  if (!divergence_.empty()) return;
  divergence_ = why;
  divergence_t_ = t;
}

void RunMetrics::AddAttitude(double t, const DroneSample& d, DroneStats& st) {
  // An axis is at its limit when the thrusters deliver visibly less than
  // commanded (1 mN, 1 mN·m: far above rounding, far below any real shortfall).
  const Vector3d shortfall = d.tau_cmd.cwiseAbs() - d.tau_applied.cwiseAbs();
  const Vector3d sat = (shortfall.array() > 1e-3).cast<double>().matrix();
  const auto bin = static_cast<std::size_t>(std::max(0.0, std::floor(t)));
  if (st.bins.size() <= bin) st.bins.resize(bin + 1);
  AttitudeBin& b = st.bins[bin];
  if (std::isfinite(d.e_psi)) b.e_psi_sq += d.e_psi * d.e_psi;
  b.r_sq += d.nu[2] * d.nu[2];
  b.saturated += sat;
  ++b.n;

  // The yaw limit cycle (MetricsOptions): saturation share and reversals of
  // the saturated moment, window by window.
  YawWindow& w = st.yaw;
  if (w.n > 0 && t - w.start_s >= opt_.unstable_window_s - 1e-9) {
    const double share = static_cast<double>(w.saturated) / static_cast<double>(w.n);
    const double rate = static_cast<double>(w.reversals) / opt_.unstable_window_s;
    if (share >= opt_.unstable_saturation && rate >= opt_.unstable_reversals_per_s &&
        unstable_.empty()) {
      unstable_ = fmt::format(
          "drone {} yaw loop unstable: a limit cycle at the thrust limit "
          "(yaw saturated {:.0f} % of {:.1f}–{:.1f} s, {:.1f} reversals/s)",
          d.id, 100.0 * share, w.start_s, t, rate);
      unstable_t_ = t;
      unstable_id_ = d.id;
    }
    w = YawWindow{t, 0, 0, 0, w.last_sign};
  }
  if (w.n == 0) w.start_s = t;
  ++w.n;
  if (sat[2] > 0.0) {
    ++w.saturated;
    const int sign = d.tau_cmd[2] > 0.0 ? 1 : -1;
    if (w.last_sign != 0 && sign != w.last_sign) ++w.reversals;
    w.last_sign = sign;
  }
}

std::string RunMetrics::below_d_in_reason() const {
  if (!below_d_in()) return "";
  return fmt::format(
      "drones {} and {} came within {:.2f} m of each other at {:.2f} s (d_in {:.2f} m)",
      below_d_in_.i, below_d_in_.j, below_d_in_.distance_m, below_d_in_.t_s, below_d_in_.d_in_m);
}

namespace {

/// Distance between two vehicles (m): 3-D, the depth difference included.
double PairDistance(const DroneSample& a, const DroneSample& b) {
  const double dz = a.z - b.z;
  return std::sqrt((a.eta.head<2>() - b.eta.head<2>()).squaredNorm() + dz * dz);
}

}  // namespace

void RunMetrics::Add(double t, const std::vector<DroneSample>& x) {
  if (!divergence_.empty()) return;  // the run ended there; keep the numbers of before
  t_last_ = t;
  ++steps_;
  CheckStates(t, x);
  if (!divergence_.empty()) return;  // a non-finite state never reaches the numbers
  const int leader = s_.LeaderId();
  const double scale = TrackScale(t, x, leader);
  const bool steady = Steady(t);
  const PairErrors e = AddPairs(t, x, scale);
  if (e.max_m > opt_.divergence_error_m) {
    Diverge(t, fmt::format("a pair is {:.1f} m off its desired distance (limit {:.0f} m)", e.max_m,
                           opt_.divergence_error_m));
  }
  AddTailError(t, steady, e);
  JudgeShapeChange(t, steady, e);
  TrackConvergence(t, steady, e);
  for (size_t k = 0; k < x.size(); ++k) {
    const DroneSample& d = x[k];
    TrackObstacleClearance(t, d);
    TrackWallClearance(t, d);
    if (!d.valid) continue;
    AddDroneFigures(t, d, drones_[k]);
    if (d.id == leader) TrackDetour(t, d);
  }
}

// Divergence of a state: not finite, or faster than max_speed_mps (m/s).
void RunMetrics::CheckStates(double t, const std::vector<DroneSample>& x) {
  for (const DroneSample& d : x) {
    if (!d.eta.allFinite() || !d.nu.allFinite()) {
      Diverge(t, fmt::format("vehicle {} state is not finite", d.id));
    } else if (d.nu.head<2>().norm() > opt_.max_speed_mps) {
      Diverge(t, fmt::format("vehicle {} at {:.1f} m/s (limit {:.1f})", d.id, d.nu.head<2>().norm(),
                             opt_.max_speed_mps));
    }
  }
}

// The formation scale (dimensionless, from the leader's sample; the last one
// while the leader does not report) and when it last changed (s).
double RunMetrics::TrackScale(double t, const std::vector<DroneSample>& x, int leader) {
  double scale = last_scale_;
  for (const DroneSample& d : x)
    if (d.id == leader && d.valid) scale = d.formation_scale;
  if (std::abs(scale - last_scale_) > 1e-12) last_change_t_ = t;
  last_scale_ = scale;
  return scale;
}

// Whether the formation is judged at t: the scale and the shape have been
// settled for settle_after_change_s (s).
bool RunMetrics::Steady(double t) const {
  const FormationSchedule& delta = s_.schedule;
  const double shape_settled = t - std::max(last_change_t_, delta.LastChangeEnd(t));
  return !delta.InTransition(t) && shape_settled >= opt_.settle_after_change_s;
}

// Every pair's distance (m): the closest pair, collisions, the formation error
// of the pairs that report, the margin to d_in and the spread in a passage.
RunMetrics::PairErrors RunMetrics::AddPairs(double t, const std::vector<DroneSample>& x,
                                            double scale) {
  PairErrors e;
  size_t p = 0;
  for (size_t a = 0; a < x.size(); ++a) {
    for (size_t b = a + 1; b < x.size(); ++b, ++p) {
      PairTrack& pt = pairs_[p];
      const double d = PairDistance(x[a], x[b]);
      TrackClosestPair(t, pt, d);
      CountCollision(pt, d);
      // The formation is judged on the drones that still report: a dead or
      // lost drone drifts off, which is a miss (or a failsafe), not divergence.
      if (x[a].valid && x[b].valid) AddPairError(t, pt, d, scale, e);
      TrackPassageSpread(pt, d, x[a], x[b]);
    }
  }
  return e;
}

// The closest approach of any two vehicles (m), which pair and when (s).
void RunMetrics::TrackClosestPair(double t, const PairTrack& pt, double d) {
  if (d < min_pair_) {
    min_pair_ = d;
    min_pair_t_ = t;
    min_i_ = pt.i;
    min_j_ = pt.j;
  }
}

// Collisions: a pair closer than collision_distance_m (m), counted once per contact.
void RunMetrics::CountCollision(PairTrack& pt, double d) {
  const bool col = d < opt_.collision_distance_m;
  if (col && !pt.in_collision) ++collisions_;
  pt.in_collision = col;
}

// One reporting pair's error against its desired distance |δ_a(t) − δ_b(t)|·scale
// (m, the depth offsets included), and its margin to d_in·scale (m).
void RunMetrics::AddPairError(double t, const PairTrack& pt, double d, double scale,
                              PairErrors& e) {
  const FormationSchedule& delta = s_.schedule;
  const double ddz = s_.vehicles[static_cast<std::size_t>(pt.a)].depth_offset -
                     s_.vehicles[static_cast<std::size_t>(pt.b)].depth_offset;
  const double desired =
      std::sqrt((delta.Offset(pt.a, t) - delta.Offset(pt.b, t)).squaredNorm() + ddz * ddz);
  const double err = d - desired * scale;
  e.max_m = std::max(e.max_m, std::abs(err));
  const double d_in = s_.collision_avoidance.d_in * scale;
  if (d - d_in < below_d_in_.margin_m) below_d_in_ = {d - d_in, d, d_in, t, pt.i, pt.j};
  e.sum_sq_m2 += err * err;
  ++e.judged;
}

// A pair's smallest and largest distance (m) while both are inside one passage.
void RunMetrics::TrackPassageSpread(PairTrack& pt, double d, const DroneSample& a,
                                    const DroneSample& b) const {
  for (const PassageSpec& ps : s_.passages) {
    if (InsidePassage(ps, a.eta.head<2>()) && InsidePassage(ps, b.eta.head<2>())) {
      pt.passage_min = std::min(pt.passage_min, d);
      pt.passage_max = std::max(pt.passage_max, d);
    }
  }
}

// Pair-distance error after the transient while steady (m²; its rms and max
// in the summary), whether or not the formation ever converged.
void RunMetrics::AddTailError(double t, bool steady, const PairErrors& e) {
  if (steady && t >= opt_.transient_s && e.judged > 0) {
    tail_sum_sq_ += e.sum_sq_m2;
    tail_n_ += e.judged;
    tail_max_ = std::max(tail_max_, e.max_m);
  }
}

// Settling after a shape change: from when (s) the largest pair error stays
// within convergence_tolerance_m, and that error (m), in the window
// [end of the change, next change) this sample lies in.
void RunMetrics::JudgeShapeChange(double t, bool steady, const PairErrors& e) {
  for (ChangeTrack& c : changes_) {
    if (t < c.end_s) break;
    if (&c != &changes_.back() && t >= (&c + 1)->at_s) continue;
    if (!steady || e.judged == 0) break;
    c.judged = true;
    if (e.max_m > opt_.convergence_tolerance_m) {
      c.good_since_t = -1.0;
    } else if (c.good_since_t < 0.0) {
      c.good_since_t = t;
    }
    c.max_error_m = std::max(c.max_error_m, e.max_m);
    break;
  }
}

// Convergence: the first steady sample (s) after which every pair stays
// within convergence_tolerance_m, and the mean squared pair error (m²) of the
// steady samples, for the rms after convergence.
void RunMetrics::TrackConvergence(double t, bool steady, const PairErrors& e) {
  if (!steady || e.judged == 0) return;
  any_steady_sample_ = true;
  if (e.max_m > opt_.convergence_tolerance_m) {
    last_violation_t_ = t;
    good_since_t_ = -1.0;
  } else if (good_since_t_ < 0.0) {
    good_since_t_ = t;
  }
  steady_errors_.emplace_back(t, e.sum_sq_m2 / static_cast<double>(e.judged));
}

// Clearance from the obstacles' surfaces (m): the smallest, whose and when (s).
void RunMetrics::TrackObstacleClearance(double t, const DroneSample& d) {
  for (const ObstacleSpec& ob : s_.obstacles) {
    const double dist = (d.eta.head<2>() - ob.At(t)).norm() - ob.radius;
    if (dist < min_obstacle_) {
      min_obstacle_ = dist;
      min_obstacle_t_ = t;
      min_obstacle_id_ = d.id;
    }
  }
}

// Clearance from the passage walls (m, negative inside a wall): the smallest,
// whose and when (s). The walls are solid from width/2 to width/2 +
// wall_thickness on each side, along the passage's length.
void RunMetrics::TrackWallClearance(double t, const DroneSample& d) {
  for (const PassageSpec& ps : s_.passages) {
    const Vector2d axis = ps.end - ps.start;
    const double len = axis.norm();
    const Vector2d a = axis / len;
    const Vector2d rel = d.eta.head<2>() - ps.start;
    const double u = a.dot(rel), w = std::abs(a.x() * rel.y() - a.y() * rel.x());
    if (u < 0.0 || u > len || w > 0.5 * ps.width + opt_.wall_thickness_m) continue;
    const double clearance = 0.5 * ps.width - w;  // negative: inside a wall
    if (clearance < min_wall_) {
      min_wall_ = clearance;
      min_wall_t_ = t;
      min_wall_id_ = d.id;
    }
  }
}

// One reporting drone's figures: attitude, its adaptive terms (c_i, ‖Ŵ_i‖,
// S_i: last and largest) and its peak commanded forces (N, N, N·m), over
// the run and after the transient.
void RunMetrics::AddDroneFigures(double t, const DroneSample& d, DroneStats& st) {
  AddAttitude(t, d, st);
  st.c = d.c;
  st.w = d.w_norm;
  st.s = d.s;
  st.c_max = std::max(st.c_max, d.c);
  st.w_max = std::max(st.w_max, d.w_norm);
  st.s_max = std::max(st.s_max, d.s);
  st.peak = st.peak.cwiseMax(d.tau_cmd.cwiseAbs());
  if (t >= opt_.transient_s) st.peak_after = st.peak_after.cwiseMax(d.tau_cmd.cwiseAbs());
}

// The leader's detour: its first and last sample with the detour active (s).
void RunMetrics::TrackDetour(double t, const DroneSample& leader) {
  if (!leader.detour_active) return;
  if (detour_start_ < 0) detour_start_ = t;
  detour_end_ = t;
}

double RunMetrics::converged_time() const {
  if (!any_steady_sample_ || good_since_t_ < 0.0) return -1.0;
  return good_since_t_;
}

nlohmann::json RunMetrics::Summary(double wall_time_s) const {
  nlohmann::json j;
  PutRun(j, wall_time_s);
  PutClosestApproaches(j);
  PutPairError(j);
  PutEnd(j);
  PutWallClearance(j);
  const double tc = converged_time();
  PutConvergence(j, tc);
  PutPassageSpread(j);
  j["formation_changes"] = ShapeChanges();
  if (detour_start_ >= 0) {
    j["detour"] = {{"start_s", detour_start_}, {"end_s", detour_end_}};
  } else {
    j["detour"] = nullptr;
  }
  j["misses"] = misses_;
  j["failsafes"] = failsafes_;
  if (has_latency_) {
    j["loop_latency_us"] = {
        {"p50", lat_p50_}, {"p99", lat_p99_}, {"max", lat_max_}, {"samples", lat_n_}};
  } else {
    j["loop_latency_us"] = nullptr;
  }
  PutDrones(j, tc);
  return j;
}

// The run: scenario, seed, clock, simulated and wall time (s), steps, and
// the real-time factor (simulated s per wall s).
void RunMetrics::PutRun(nlohmann::json& j, double wall_time_s) const {
  j["scenario"] = s_.name;
  j["seed"] = s_.seed;
  j["clock"] = s_.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  j["sim_time_s"] = t_last_;
  j["wall_time_s"] = wall_time_s;
  j["steps"] = steps_;
  j["real_time_factor"] = wall_time_s > 0 ? t_last_ / wall_time_s : 0.0;
}

// Closest approaches (m, with whose and when, s): of two vehicles, of a
// vehicle to an obstacle's surface; the collisions; the pair that came
// within d_in.
void RunMetrics::PutClosestApproaches(nlohmann::json& j) const {
  if (steps_ == 0 || min_pair_ > 1e299) {  // nothing recorded, or one vehicle
    j["min_pair_distance_m"] = nullptr;
    j["min_pair"] = nullptr;
    j["min_pair_time_s"] = nullptr;
  } else {
    j["min_pair_distance_m"] = min_pair_;
    j["min_pair"] = {min_i_, min_j_};
    j["min_pair_time_s"] = min_pair_t_;
  }
  if (s_.obstacles.empty() || steps_ == 0) {
    j["min_obstacle_distance_m"] = nullptr;
  } else {
    j["min_obstacle_distance_m"] = min_obstacle_;
    j["min_obstacle_vehicle"] = min_obstacle_id_;
    j["min_obstacle_time_s"] = min_obstacle_t_;
  }
  j["collisions"] = collisions_;
  if (below_d_in()) {
    j["min_pair_below_d_in"] = {{"pair", {below_d_in_.i, below_d_in_.j}},
                                {"distance_m", below_d_in_.distance_m},
                                {"d_in_m", below_d_in_.d_in_m},
                                {"time_s", below_d_in_.t_s}};
  } else {
    j["min_pair_below_d_in"] = nullptr;
  }
}

// Pair-distance error after the transient, while steady (m): rms and max.
void RunMetrics::PutPairError(nlohmann::json& j) const {
  if (tail_n_ > 0) {
    j["pair_error_rms_m"] = std::sqrt(tail_sum_sq_ / static_cast<double>(tail_n_));
    j["pair_error_max_m"] = tail_max_;
  } else {
    j["pair_error_rms_m"] = nullptr;
    j["pair_error_max_m"] = nullptr;
  }
}

// How the run went wrong, if it did: an unstable yaw loop, a divergence (when, s; why).
void RunMetrics::PutEnd(nlohmann::json& j) const {
  if (unstable_.empty()) {
    j["unstable"] = nullptr;
  } else {
    j["unstable"] = {{"time_s", unstable_t_}, {"drone", unstable_id_}, {"reason", unstable_}};
  }
  if (divergence_.empty()) {
    j["diverged"] = nullptr;
  } else {
    j["diverged"] = {{"time_s", divergence_t_}, {"reason", divergence_}};
  }
}

// The smallest clearance from the passage walls (m), whose and when (s).
void RunMetrics::PutWallClearance(nlohmann::json& j) const {
  if (s_.passages.empty() || min_wall_ > 1e299) {
    j["min_wall_distance_m"] = nullptr;
  } else {
    j["min_wall_distance_m"] = min_wall_;
    j["min_wall_vehicle"] = min_wall_id_;
    j["min_wall_time_s"] = min_wall_t_;
  }
}

// Convergence time tc (s) and the rms of the steady pair errors from tc on (m).
void RunMetrics::PutConvergence(nlohmann::json& j, double tc) const {
  if (tc < 0) {
    j["converged_time_s"] = nullptr;
    j["formation_rms_m"] = nullptr;
    return;
  }
  j["converged_time_s"] = tc;
  double sum = 0;
  long n = 0;
  for (const auto& [t, e2] : steady_errors_) {
    if (t >= tc) {
      sum += e2;
      ++n;
    }
  }
  j["formation_rms_m"] = n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

// The smallest and largest pair distance inside a passage (m).
void RunMetrics::PutPassageSpread(nlohmann::json& j) const {
  double pmin = 1e300, pmax = -1e300;
  for (const PairTrack& p : pairs_) {
    pmin = std::min(pmin, p.passage_min);
    pmax = std::max(pmax, p.passage_max);
  }
  if (pmax < pmin) {
    j["passage_pair_distance_m"] = nullptr;
  } else {
    j["passage_pair_distance_m"] = {{"min", pmin}, {"max", pmax}};
  }
}

// Per shape change: its window (s), the time to converge after its blend
// (s) and the largest pair error once settled (m).
nlohmann::json RunMetrics::ShapeChanges() const {
  using nlohmann::json;
  json changes = json::array();
  for (const ChangeTrack& c : changes_) {
    json cj = {{"at_s", c.at_s}, {"end_s", c.end_s}, {"shape", c.shape}};
    // Converged: within tolerance from some sample until the next change
    // (or the end of the run), counted from the end of the blend.
    cj["converged_after_s"] =
        c.judged && c.good_since_t >= 0.0 ? json(c.good_since_t - c.end_s) : json(nullptr);
    cj["max_pair_error_m"] = c.judged ? json(c.max_error_m) : json(nullptr);
    changes.push_back(cj);
  }
  return changes;
}

// Per drone: attitude (AttitudeJson), adaptive terms and peak forces; and the
// worst drone's attitude figures. Attitude is taken after convergence (from
// the transient's end when the formation never converged); a run that ended
// within its transient (diverged, unstable) is judged over all of it.
void RunMetrics::PutDrones(nlohmann::json& j, double tc) const {
  const double attitude_from = tc >= 0.0 ? tc : t_last_ > opt_.transient_s ? opt_.transient_s : 0.0;
  j["attitude_from_s"] = attitude_from;
  nlohmann::json drones = nlohmann::json::array();
  WorstAttitude worst;
  for (const DroneStats& d : drones_) {
    drones.push_back(
        {{"id", d.id},
         {"attitude", AttitudeJson(BinsFrom(d, attitude_from), worst)},
         {"c", d.c},
         {"c_max", d.c_max},
         {"w_norm", d.w},
         {"w_norm_max", d.w_max},
         {"s", d.s},
         {"s_max", d.s_max},
         {"peak_tau", {d.peak[0], d.peak[1], d.peak[2]}},
         {"peak_tau_after_transient", {d.peak_after[0], d.peak_after[1], d.peak_after[2]}}});
  }
  j["drones"] = drones;
  if (worst.any) {
    j["heading_error_rms_deg"] = worst.heading_deg;
    j["yaw_rate_rms_radps"] = worst.yaw_rate_radps;
    j["saturated_fraction_max"] = worst.saturated;
  } else {
    j["heading_error_rms_deg"] = nullptr;
    j["yaw_rate_rms_radps"] = nullptr;
    j["saturated_fraction_max"] = nullptr;
  }
}

// A drone's attitude bins summed from the second `from_s` on (rad², (rad/s)², samples).
RunMetrics::AttitudeBin RunMetrics::BinsFrom(const DroneStats& d, double from_s) {
  AttitudeBin sum;
  for (std::size_t b = static_cast<std::size_t>(std::ceil(from_s - 1e-9)); b < d.bins.size(); ++b) {
    sum.e_psi_sq += d.bins[b].e_psi_sq;
    sum.r_sq += d.bins[b].r_sq;
    sum.saturated += d.bins[b].saturated;
    sum.n += d.bins[b].n;
  }
  return sum;
}

// One drone's attitude: rms heading error (deg), rms yaw rate (rad/s), share
// of samples with each thrust axis at its limit; null without samples.
// Folds them into the worst drone's.
nlohmann::json RunMetrics::AttitudeJson(const AttitudeBin& sum, WorstAttitude& worst) {
  if (sum.n == 0) return nullptr;
  const double n = static_cast<double>(sum.n);
  const double heading = std::sqrt(sum.e_psi_sq / n) * 180.0 / std::numbers::pi;
  const double yaw_rate = std::sqrt(sum.r_sq / n);
  const Vector3d share = sum.saturated / n;
  worst.heading_deg = std::max(worst.heading_deg, heading);
  worst.yaw_rate_radps = std::max(worst.yaw_rate_radps, yaw_rate);
  worst.saturated = std::max(worst.saturated, share.maxCoeff());
  worst.any = true;
  return {{"heading_error_rms_deg", heading},
          {"yaw_rate_rms_radps", yaw_rate},
          {"saturated_fraction", {share[0], share[1], share[2]}}};
}

}  // namespace shoal
