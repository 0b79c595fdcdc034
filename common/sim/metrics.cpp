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

void RunMetrics::Add(double t, const std::vector<DroneSample>& x) {
  if (!divergence_.empty()) return;  // the run ended there; keep the numbers of before
  t_last_ = t;
  ++steps_;
  for (const DroneSample& d : x) {
    if (!d.eta.allFinite() || !d.nu.allFinite()) {
      Diverge(t, fmt::format("vehicle {} state is not finite", d.id));
    } else if (d.nu.head<2>().norm() > opt_.max_speed_mps) {
      Diverge(t, fmt::format("vehicle {} at {:.1f} m/s (limit {:.1f})", d.id, d.nu.head<2>().norm(),
                             opt_.max_speed_mps));
    }
  }
  if (!divergence_.empty()) return;  // a non-finite state never reaches the numbers
  const int leader = s_.LeaderId();
  double scale = last_scale_;
  for (const DroneSample& d : x)
    if (d.id == leader && d.valid) scale = d.formation_scale;
  if (std::abs(scale - last_scale_) > 1e-12) last_change_t_ = t;
  last_scale_ = scale;
  // Judged only once the scale and the shape have settled.
  const FormationSchedule& delta = s_.schedule;
  const double shape_settled = t - std::max(last_change_t_, delta.LastChangeEnd(t));
  const bool steady = !delta.InTransition(t) && shape_settled >= opt_.settle_after_change_s;

  size_t p = 0;
  double max_err = 0.0, sum_sq = 0.0;
  long judged = 0;  // pairs whose both drones report
  for (size_t a = 0; a < x.size(); ++a) {
    for (size_t b = a + 1; b < x.size(); ++b, ++p) {
      PairTrack& pt = pairs_[p];
      const double dz = x[a].z - x[b].z;
      const double d = std::sqrt((x[a].eta.head<2>() - x[b].eta.head<2>()).squaredNorm() + dz * dz);
      if (d < min_pair_) {
        min_pair_ = d;
        min_pair_t_ = t;
        min_i_ = pt.i;
        min_j_ = pt.j;
      }
      const bool col = d < opt_.collision_distance_m;
      if (col && !pt.in_collision) ++collisions_;
      pt.in_collision = col;
      // The formation is judged on the drones that still report: a dead or
      // lost drone drifts off, which is a miss (or a failsafe), not divergence.
      if (x[a].valid && x[b].valid) {
        const double ddz = s_.vehicles[static_cast<std::size_t>(pt.a)].depth_offset -
                           s_.vehicles[static_cast<std::size_t>(pt.b)].depth_offset;
        const double desired =
            std::sqrt((delta.Offset(pt.a, t) - delta.Offset(pt.b, t)).squaredNorm() + ddz * ddz);
        const double err = d - desired * scale;
        max_err = std::max(max_err, std::abs(err));
        const double d_in = s_.collision_avoidance.d_in * scale;
        if (d - d_in < below_d_in_.margin_m) below_d_in_ = {d - d_in, d, d_in, t, pt.i, pt.j};
        sum_sq += err * err;
        ++judged;
      }
      for (const PassageSpec& ps : s_.passages) {
        if (InsidePassage(ps, x[a].eta.head<2>()) && InsidePassage(ps, x[b].eta.head<2>())) {
          pt.passage_min = std::min(pt.passage_min, d);
          pt.passage_max = std::max(pt.passage_max, d);
        }
      }
    }
  }
  if (max_err > opt_.divergence_error_m) {
    Diverge(t, fmt::format("a pair is {:.1f} m off its desired distance (limit {:.0f} m)", max_err,
                           opt_.divergence_error_m));
  }
  if (steady && t >= opt_.transient_s && judged > 0) {
    tail_sum_sq_ += sum_sq;
    tail_n_ += judged;
    tail_max_ = std::max(tail_max_, max_err);
  }
  // The change in whose window [end, next change) this sample lies.
  for (ChangeTrack& c : changes_) {
    if (t < c.end_s) break;
    if (&c != &changes_.back() && t >= (&c + 1)->at_s) continue;
    if (!steady || judged == 0) break;
    c.judged = true;
    if (max_err > opt_.convergence_tolerance_m) {
      c.good_since_t = -1.0;
    } else if (c.good_since_t < 0.0) {
      c.good_since_t = t;
    }
    c.max_error_m = std::max(c.max_error_m, max_err);
    break;
  }
  if (steady && judged > 0) {
    any_steady_sample_ = true;
    if (max_err > opt_.convergence_tolerance_m) {
      last_violation_t_ = t;
      good_since_t_ = -1.0;
    } else if (good_since_t_ < 0.0) {
      good_since_t_ = t;
    }
    if (judged > 0) steady_errors_.emplace_back(t, sum_sq / static_cast<double>(judged));
  }

  for (size_t k = 0; k < x.size(); ++k) {
    const DroneSample& d = x[k];
    for (const ObstacleSpec& ob : s_.obstacles) {
      const double dist = (d.eta.head<2>() - ob.At(t)).norm() - ob.radius;
      if (dist < min_obstacle_) {
        min_obstacle_ = dist;
        min_obstacle_t_ = t;
        min_obstacle_id_ = d.id;
      }
    }
    // Passage walls: solid from width/2 to width/2 + wall_thickness on each
    // side, along the passage's length.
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
    if (!d.valid) continue;
    DroneStats& st = drones_[k];
    AddAttitude(t, d, st);
    st.c = d.c;
    st.w = d.w_norm;
    st.s = d.s;
    st.c_max = std::max(st.c_max, d.c);
    st.w_max = std::max(st.w_max, d.w_norm);
    st.s_max = std::max(st.s_max, d.s);
    st.peak = st.peak.cwiseMax(d.tau_cmd.cwiseAbs());
    if (t >= opt_.transient_s) st.peak_after = st.peak_after.cwiseMax(d.tau_cmd.cwiseAbs());
    if (d.id == leader && d.detour_active) {
      if (detour_start_ < 0) detour_start_ = t;
      detour_end_ = t;
    }
  }
}

double RunMetrics::converged_time() const {
  if (!any_steady_sample_ || good_since_t_ < 0.0) return -1.0;
  return good_since_t_;
}

nlohmann::json RunMetrics::Summary(double wall_time_s) const {
  using nlohmann::json;
  json j;
  j["scenario"] = s_.name;
  j["seed"] = s_.seed;
  j["clock"] = s_.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  j["sim_time_s"] = t_last_;
  j["wall_time_s"] = wall_time_s;
  j["steps"] = steps_;
  j["real_time_factor"] = wall_time_s > 0 ? t_last_ / wall_time_s : 0.0;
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
  if (tail_n_ > 0) {
    j["pair_error_rms_m"] = std::sqrt(tail_sum_sq_ / static_cast<double>(tail_n_));
    j["pair_error_max_m"] = tail_max_;
  } else {
    j["pair_error_rms_m"] = nullptr;
    j["pair_error_max_m"] = nullptr;
  }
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
  if (s_.passages.empty() || min_wall_ > 1e299) {
    j["min_wall_distance_m"] = nullptr;
  } else {
    j["min_wall_distance_m"] = min_wall_;
    j["min_wall_vehicle"] = min_wall_id_;
    j["min_wall_time_s"] = min_wall_t_;
  }
  const double tc = converged_time();
  if (tc < 0) {
    j["converged_time_s"] = nullptr;
    j["formation_rms_m"] = nullptr;
  } else {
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
  j["formation_changes"] = changes;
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
  // Attitude after convergence (from the transient's end when the formation
  // never converged): heading error, yaw rate, time at the thrust limits.
  // A run that ended within its transient (diverged, unstable) is judged
  // over all of it.
  const double attitude_from = tc >= 0.0 ? tc : t_last_ > opt_.transient_s ? opt_.transient_s : 0.0;
  j["attitude_from_s"] = attitude_from;
  json drones = json::array();
  double worst_heading = 0.0, worst_yaw_rate = 0.0, worst_sat = 0.0;
  bool any_attitude = false;
  for (const DroneStats& d : drones_) {
    AttitudeBin sum;
    for (std::size_t b = static_cast<std::size_t>(std::ceil(attitude_from - 1e-9));
         b < d.bins.size(); ++b) {
      sum.e_psi_sq += d.bins[b].e_psi_sq;
      sum.r_sq += d.bins[b].r_sq;
      sum.saturated += d.bins[b].saturated;
      sum.n += d.bins[b].n;
    }
    json att = nullptr;
    if (sum.n > 0) {
      const double n = static_cast<double>(sum.n);
      const double heading = std::sqrt(sum.e_psi_sq / n) * 180.0 / std::numbers::pi;
      const double yaw_rate = std::sqrt(sum.r_sq / n);
      const Vector3d share = sum.saturated / n;
      att = {{"heading_error_rms_deg", heading},
             {"yaw_rate_rms_radps", yaw_rate},
             {"saturated_fraction", {share[0], share[1], share[2]}}};
      worst_heading = std::max(worst_heading, heading);
      worst_yaw_rate = std::max(worst_yaw_rate, yaw_rate);
      worst_sat = std::max(worst_sat, share.maxCoeff());
      any_attitude = true;
    }
    drones.push_back(
        {{"id", d.id},
         {"attitude", att},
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
  if (any_attitude) {
    j["heading_error_rms_deg"] = worst_heading;
    j["yaw_rate_rms_radps"] = worst_yaw_rate;
    j["saturated_fraction_max"] = worst_sat;
  } else {
    j["heading_error_rms_deg"] = nullptr;
    j["yaw_rate_rms_radps"] = nullptr;
    j["saturated_fraction_max"] = nullptr;
  }
  return j;
}

}  // namespace shoal
