// SPDX-License-Identifier: Apache-2.0
#include "sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "control/leadership.hpp"

namespace shoal {
namespace {

VehicleParams VehicleFor(const Scenario& s) {
  VehicleParams p = s.vehicle;
  p.unmodelled_dynamics = s.disturbance.paper_eq33;
  p.disturbance = s.disturbance.paper_eq33;
  p.current_ned = s.disturbance.current;
  return p;
}

Vehicle6State To6(const VehicleState& s) {
  Vehicle6State x;
  x.eta << s.eta[0], s.eta[1], s.z, s.phi, s.theta, s.eta[2];
  x.nu << s.nu[0], s.nu[1], s.w, s.p, s.q, s.nu[2];
  return x;
}

VehicleState From6(const Vehicle6State& x) {
  VehicleState s;
  s.eta = Vector3d(x.eta[0], x.eta[1], x.eta[5]);
  s.nu = Vector3d(x.nu[0], x.nu[1], x.nu[5]);
  s.z = x.eta[2];
  s.phi = x.eta[3];
  s.theta = x.eta[4];
  s.w = x.nu[2];
  s.p = x.nu[3];
  s.q = x.nu[4];
  return s;
}

}  // namespace

double DepthRate(const VehicleState& s) {
  // ż = −sθ·u + cθ·sφ·v + cθ·cφ·w ([Fossen 2021] eq. 2.40, third row of R_nb).
  return -std::sin(s.theta) * s.nu[0] + std::cos(s.theta) * std::sin(s.phi) * s.nu[1] +
         std::cos(s.theta) * std::cos(s.phi) * s.w;
}

bool InsidePassage(const PassageSpec& p, const Vector2d& q) {
  const Vector2d axis = p.end - p.start;
  const double len = axis.norm();
  if (len <= 0.0) return false;
  const Vector2d a = axis / len;
  const Vector2d d = q - p.start;
  const double u = a.dot(d);
  const double w = a.x() * d.y() - a.y() * d.x();
  return u >= 0.0 && u <= len && std::abs(w) <= 0.5 * p.width;
}

World::World(const Scenario& s)
    : s_(s),
      model_(VehicleFor(s)),
      path_(s.reference.waypoints, s.reference.speed_mps, s.reference.corner_radius_m),
      period_(s.ControlPeriod()),
      substeps_(static_cast<int>(std::llround(period_ / s.rates.integration_step_s))),
      camera_every_(static_cast<std::uint64_t>(
          std::max<long long>(1, std::llround(s.rates.control_hz / s.rates.camera_hz)))),
      rng_(s.seed) {
  for (const VehicleSpec& v : s.vehicles) {
    VehicleTruth t;
    t.id = v.id;
    t.state.eta = v.initial;
    t.state.eta[2] = WrapAngle(t.state.eta[2]);
    t.state.nu = v.initial_nu;
    t.state.z = v.initial_depth;
    truth_.push_back(t);
  }
  if (s.six_dof()) {
    model6_.emplace(s.vehicle6);
    alloc6_.emplace(s.vehicle6);
  }
  const size_t n = truth_.size();
  for (const VehicleSpec& v : s.vehicles) {
    has_fix_.push_back(s.SensesReference(v.id));
    std::vector<bool> row(n, false);
    for (int j : s.Senses(v.id)) row[static_cast<std::size_t>(IndexOf(j))] = true;
    senses_.push_back(row);
  }
  enum Kind { kCamera = 1, kOwnState = 2, kAcoustic = 3 };
  camera_links_.resize(n);
  acoustic_links_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int id = truth_[i].id;
    for (size_t j = 0; j < n; ++j) {
      camera_links_[i].emplace_back(s.channel.camera,
                                    channel::LinkSeed(s.seed, kCamera, id, truth_[j].id));
    }
    own_links_.emplace_back(s.channel.own_state, channel::LinkSeed(s.seed, kOwnState, id, id));
    for (size_t j = 0; j < n; ++j) {
      acoustic_links_[i].emplace_back(s.channel.acoustic.link,
                                      channel::LinkSeed(s.seed, kAcoustic, id, truth_[j].id));
    }
    own_latest_.push_back({truth_[i].state.eta[2], truth_[i].state.nu, 0.0, truth_[i].state.z,
                           DepthRate(truth_[i].state)});
  }
  lost_.assign(n, false);
  active_leader_ = s.LeaderId();
  camera_queue_.resize(n);
  in_view_.resize(n);
  own_queue_.resize(n);
  inbox_.resize(n);
}

namespace {

/// Moves the items of `queue` due at `t` (in delivery order) to `deliver`,
/// keeps the rest.
template <typename T, typename F>
void TakeDue(std::vector<T>& queue, double t, F&& deliver) {
  constexpr double kSlack = 1e-9;
  // (at, seq) is a total order (seq is unique), so std::sort gives the one
  // order a stable sort would, and unlike std::stable_sort it never
  // allocates a buffer: the plant's step stays allocation-free.
  std::sort(queue.begin(), queue.end(),
            [](const T& a, const T& b) { return a.at < b.at || (a.at == b.at && a.seq < b.seq); });
  size_t k = 0;
  for (; k < queue.size() && queue[k].at <= t + kSlack; ++k) deliver(queue[k].value);
  queue.erase(queue.begin(), queue.begin() + static_cast<long>(k));
}

}  // namespace

World::ChannelStats World::channel_stats() const {
  ChannelStats c;
  auto add = [](channel::LinkStats& sum, const channel::LinkStats& s) {
    sum.offered += s.offered;
    sum.rate_limited += s.rate_limited;
    sum.lost += s.lost;
    sum.delivered += s.delivered;
  };
  for (const auto& links : camera_links_)
    for (const auto& l : links) add(c.camera, l.stats());
  for (const auto& l : own_links_) add(c.own_state, l.stats());
  for (const auto& links : acoustic_links_)
    for (const auto& l : links) add(c.acoustic, l.stats());
  c.acoustic_out_of_range = acoustic_out_of_range_;
  return c;
}

int World::IndexOf(int id) const {
  for (size_t k = 0; k < truth_.size(); ++k)
    if (truth_[k].id == id) return static_cast<int>(k);
  return -1;
}

double World::SensorStamp(double t) {
  // Sensor clocks tick in integer nanoseconds (as the wire does), so a
  // stamp means the same double in every process.
  return static_cast<double>(std::llround(t * 1e9)) / 1e9;
}

bool World::InCameraView(int i, int j, Vector2d& rel_b) const {
  const VehicleState& me = truth_[i].state;
  const CameraSpec& cam = s_.sensors.camera;
  rel_b = Rot2(me.eta[2]).transpose() * (truth_[j].state.eta.head<2>() - me.eta.head<2>());
  if (rel_b.norm() > cam.range_m) return false;
  if (cam.fov_deg >= 360.0) return true;
  const double half_fov = 0.5 * cam.fov_deg * std::numbers::pi / 180.0;
  return std::abs(std::atan2(rel_b.y(), rel_b.x())) <= half_fov;
}

void World::ObserveVehicles(int i, Measurement& m) {
  if (IsCameraStep()) TakeImages(i);
  DeliverImages(i, m);
}

int World::VehiclesInImage(int i) {
  // Every vehicle in range and field of view is in the image, whether or
  // not the sensing graph lists it: the graph says whom the consensus uses,
  // not whom a drone can see (and must not hit). Beyond the IDL's bound
  // the nearest are kept.
  // The graph's neighbours come first (the consensus needs them), then
  // the nearest of the others.
  int n_seen = 0;
  for (int j = 0; j < size(); ++j) {
    Vector2d rel_b;
    if (j == i || !InCameraView(i, j, rel_b)) continue;
    in_view_[static_cast<std::size_t>(n_seen++)] = {senses_[i][j] ? 0 : 1, rel_b.norm(), j};
  }
  if (n_seen > kMaxNeighbours) {
    std::nth_element(in_view_.begin(), in_view_.begin() + kMaxNeighbours,
                     in_view_.begin() + n_seen);
    n_seen = kMaxNeighbours;
  }
  // Noise is drawn in a fixed order (vehicle, neighbour by index,
  // component) so a run is reproducible from its seed.
  std::sort(in_view_.begin(), in_view_.begin() + n_seen,
            [](const auto& a, const auto& b) { return std::get<2>(a) < std::get<2>(b); });
  return n_seen;
}

void World::TakeImages(int i) {
  const VehicleState& me = truth_[i].state;
  const double t = time();
  const Matrix2d rt = Rot2(me.eta[2]).transpose();
  const Vector2d v_i = Rot2(me.eta[2]) * me.nu.head<2>();
  const double stamp = SensorStamp(t);
  const int n_seen = VehiclesInImage(i);
  for (int k = 0; k < n_seen; ++k) {
    const int j = std::get<2>(in_view_[static_cast<std::size_t>(k)]);
    const NeighbourObservation o = ImageOf(i, j, rt, v_i, stamp);
    if (const auto at = camera_links_[i][j].Offer(t)) camera_queue_[i].push_back({*at, seq_++, o});
  }
}

NeighbourObservation World::ImageOf(int i, int j, const Matrix2d& rt, const Vector2d& v_i,
                                    double stamp) {
  const VehicleState& me = truth_[i].state;
  const VehicleState& other = truth_[j].state;
  const CameraSpec& cam = s_.sensors.camera;
  NeighbourObservation o;
  o.id = truth_[j].id;
  o.stamp_s = stamp;
  const Vector2d v_j = Rot2(other.eta[2]) * other.nu.head<2>();
  o.p_ij_b = rt * (other.eta.head<2>() - me.eta.head<2>());
  o.psi_ij = WrapAngle(other.eta[2] - me.eta[2]);
  o.v_ij_b = rt * (v_j - v_i);
  o.r_ij = other.nu[2] - me.nu[2];
  if (model6_) {
    o.dz = other.z - me.z;
    o.dz_rate = DepthRate(other) - DepthRate(me);
  }
  if (cam.noise_pos_m > 0.0) {
    o.p_ij_b += cam.noise_pos_m * Vector2d(normal_(rng_), normal_(rng_));
  }
  if (cam.noise_psi_rad > 0.0) o.psi_ij = WrapAngle(o.psi_ij + cam.noise_psi_rad * normal_(rng_));
  if (cam.noise_vel_mps > 0.0) {
    o.v_ij_b += cam.noise_vel_mps * Vector2d(normal_(rng_), normal_(rng_));
  }
  return o;
}

void World::DeliverImages(int i, Measurement& m) {
  // What arrives now: for each neighbour only its newest image (an older one
  // arriving with it is superseded). Past the bound, a graph neighbour
  // takes the place of another vehicle.
  const std::vector<bool>& senses = senses_[i];
  auto graph = [&](int id) {
    const int j = IndexOf(id);
    return j >= 0 && senses[static_cast<std::size_t>(j)];
  };
  TakeDue(camera_queue_[i], time(), [&](const NeighbourObservation& o) {
    for (int k = 0; k < m.n_neighbours; ++k) {
      if (m.neighbours[k].id == o.id) {
        if (o.stamp_s > m.neighbours[k].stamp_s) m.neighbours[k] = o;
        return;
      }
    }
    if (m.n_neighbours < kMaxNeighbours) {
      m.neighbours[m.n_neighbours++] = o;
      return;
    }
    if (!graph(o.id)) return;
    for (int k = 0; k < m.n_neighbours; ++k) {
      if (!graph(m.neighbours[k].id)) {
        m.neighbours[k] = o;
        return;
      }
    }
  });
}

void World::SenseContacts(int i, Measurement& m) {
  const VehicleState& me = truth_[i].state;
  const double t = time();
  const Matrix2d rt = Rot2(me.eta[2]).transpose();
  const Vector2d p_i = me.eta.head<2>();
  const Vector2d v_i = Rot2(me.eta[2]) * me.nu.head<2>();
  // Sonar contacts within range, at most kMaxObstacles: when more are in
  // range the nearest surfaces are kept (a new contact replaces the farthest).
  auto contact = [&](const Vector2d& rel_n, const Vector2d& v_n, double radius, bool hull) {
    const double range = rel_n.norm();
    if (range > s_.sensors.sonar_range_m) return;
    int slot = m.n_obstacles;
    if (slot >= kMaxObstacles) {
      slot = 0;
      for (int k = 1; k < kMaxObstacles; ++k) {
        if (m.obstacles[k].p_io_b.norm() - m.obstacles[k].radius >
            m.obstacles[slot].p_io_b.norm() - m.obstacles[slot].radius)
          slot = k;
      }
      if (m.obstacles[slot].p_io_b.norm() - m.obstacles[slot].radius <= range - radius) return;
    } else {
      ++m.n_obstacles;
    }
    ObstacleObservation& o = m.obstacles[slot];
    o.p_io_b = rt * rel_n;
    o.radius = radius;
    o.v_io_b = rt * (v_n - v_i);
    o.hull = hull;
  };
  for (const ObstacleSpec& ob : s_.obstacles)
    contact(ob.At(t) - p_i, ob.velocity, ob.radius, false);
  // Vehicles are hulls to the sonar. A lost one is a hull adrift, reported
  // as an obstacle, so the one leading plans its detour around it
  // (Algorithm 1). A live one the camera does not see (behind it, or beyond
  // its range) is reported as a vehicle's hull (hull = true): the drone
  // keeps its avoidance distance from it (eq. 27), and neither plans a
  // detour around it nor treats it as an obstacle.
  for (int j = 0; j < size(); ++j) {
    Vector2d rel_b;
    if (j == i || (!lost_[j] && InCameraView(i, j, rel_b))) continue;
    const VehicleState& hull = truth_[j].state;
    contact(hull.eta.head<2>() - p_i, Rot2(hull.eta[2]) * hull.nu.head<2>(), kHullRadiusM,
            !lost_[j]);
  }
}

void World::Measure(int i, Measurement& m) {
  m = Measurement{};
  m.step = step_;
  m.t_s = time();
  // Sensor by sensor, in this order: the random draws (channel links, camera
  // noise) and the delivery sequence depend on it, and a run must be
  // reproducible from its seed.
  MeasureOwnState(i, m);
  ObserveVehicles(i, m);
  SenseContacts(i, m);
  SensePassage(i, m);
  ListLost(m);
  LeaderFix(i, m);
  DeliverAcoustic(i, m);
}

void World::MeasureOwnState(int i, Measurement& m) {
  const VehicleState& me = truth_[i].state;
  const double t = time();
  // Own-state sensors: the sample of now goes through its link; the drone
  // gets the newest one delivered by now (held when late or lost).
  if (const auto at = own_links_[i].Offer(t)) {
    own_queue_[i].push_back(
        {*at, seq_++,
         OwnSample{me.eta[2], me.nu, SensorStamp(t), me.z, model6_ ? DepthRate(me) : 0.0}});
  }
  TakeDue(own_queue_[i], t, [&](const OwnSample& o) { own_latest_[i] = o; });
  m.own_stamp_s = own_latest_[i].taken_s;
  m.psi = own_latest_[i].psi;
  m.nu = own_latest_[i].nu;
  m.depth = own_latest_[i].depth;
  m.depth_rate = own_latest_[i].depth_rate;
}

void World::SensePassage(int i, Measurement& m) const {
  const VehicleState& me = truth_[i].state;
  // The passage ahead: nearest one whose axis the vehicle is on and roughly
  // aligned with (within 60°). u: distance along the axis (entrance → exit)
  // from the entrance, w: across it (m, NED); align: own heading minus the
  // axis' (rad).
  const Vector2d p_i = me.eta.head<2>();
  double best = std::numeric_limits<double>::infinity();
  for (const PassageSpec& ps : s_.passages) {
    const Vector2d axis = ps.end - ps.start;
    const double len = axis.norm();
    const Vector2d a = axis / len;
    const Vector2d d = p_i - ps.start;
    const double u = a.dot(d);
    const double w = a.x() * d.y() - a.y() * d.x();
    const double align = WrapAngle(me.eta[2] - std::atan2(a.y(), a.x()));
    const double range = s_.sensors.passage_range_m;
    if (u < -range || u > len + range || std::abs(w) > ps.width ||
        std::abs(align) > std::numbers::pi / 3.0)
      continue;
    if (std::abs(u) < best) {
      best = std::abs(u);
      m.passage = {true, ps.width, ps.delta, -u, len, -align};
    }
  }
}

void World::ListLost(Measurement& m) const {
  for (size_t j = 0; j < lost_ids_.size() && m.n_lost < kMaxLost; ++j)
    m.lost[m.n_lost++] = lost_ids_[j];
}

void World::LeaderFix(int i, Measurement& m) const {
  const double t = time();
  // The positioning fix and the reference go to the vehicle that leads: the
  // leader, or after its loss its successor (Assumption 2 moves with the role).
  const bool leads = truth_[i].id == active_leader_ && !lost_[i];
  if (leads || (has_fix_[i] && active_leader_ == s_.LeaderId())) {
    m.has_fix = true;
    m.eta = truth_[i].state.eta;
    m.has_reference = true;
    m.reference = path_.At(t);
    if (model6_) s_.reference.depth.At(t, m.reference.z, m.reference.z_rate);
  }
}

void World::DeliverAcoustic(int i, Measurement& m) {
  TakeDue(inbox_[i], time(), [&](const AcousticMessage& a) {
    if (m.n_acoustic < kMaxAcoustic) m.acoustic[m.n_acoustic++] = a;  // the modem's buffer
  });
}

void World::SetLost(int i, bool lost) {
  if (lost_[i] == lost) return;
  lost_[i] = lost;
  lost_ids_.clear();
  for (size_t k = 0; k < truth_.size(); ++k)
    if (lost_[k]) lost_ids_.push_back(truth_[k].id);
  std::sort(lost_ids_.begin(), lost_ids_.end());
  active_leader_ = ActiveLeader(s_.LeaderId(), s_.faults.leader_successors, lost_ids_);
}

bool World::SetCommand(int i, const Vector3d& tau, double tau_z) {
  // The 3-DOF model ignores tau_z, whatever it holds.
  const bool ok = tau.allFinite() && (!model6_ || std::isfinite(tau_z));
  VehicleTruth& v = truth_[i];
  v.tau_cmd = ok ? tau : Vector3d::Zero();
  if (!model6_) {
    v.tau_applied = model_.Saturate(v.tau_cmd);
    return ok;
  }
  v.tau_cmd_z = ok ? tau_z : 0.0;
  Vector6d wanted;
  wanted << v.tau_cmd[0], v.tau_cmd[1], v.tau_cmd_z, 0.0, 0.0, v.tau_cmd[2];
  v.tau6_applied = alloc6_->Applied(alloc6_->Allocate(wanted));
  v.tau_applied = Vector3d(v.tau6_applied[0], v.tau6_applied[1], v.tau6_applied[5]);
  v.tau_applied_z = v.tau6_applied[2];
  return ok;
}

void World::SendAcoustic(int i, const AcousticMessage& msg) {
  const Vector2d p = truth_[i].state.eta.head<2>();
  const channel::AcousticSpec& ac = s_.channel.acoustic;
  for (size_t j = 0; j < truth_.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const double d = (truth_[j].state.eta.head<2>() - p).norm();
    if (d > ac.range_m) {
      ++acoustic_out_of_range_;
      continue;
    }
    if (const auto at = acoustic_links_[i][j].OfferWithExtraDelay(msg.sent_s, ac.Latency(d))) {
      inbox_[j].push_back({*at, seq_++, msg});
    }
  }
}

void World::Advance() {
  const double h = s_.rates.integration_step_s;
  const double t0 = time();
  for (VehicleTruth& v : truth_) {
    if (model6_) {
      // The disturbance of eq. 33 acts on surge, sway and yaw as in 3 DOF;
      // the 6-DOF model's own terms (Coriolis, quadratic damping, restoring)
      // take the place of the unmodelled f_i of eq. 33. Held per substep.
      Vehicle6State x = To6(v.state);
      const AttitudeSpec& att = s_.attitude;
      for (int k = 0; k < substeps_; ++k) {
        if (att.hold_level) {
          // The autopilot's levelling moments join the drone's command.
          Vector6d wanted;
          wanted << v.tau_cmd[0], v.tau_cmd[1], v.tau_cmd_z,
              -att.k_angle * x.eta[3] - att.k_rate * x.nu[3],
              -att.k_angle * x.eta[4] - att.k_rate * x.nu[4], v.tau_cmd[2];
          v.tau6_applied = alloc6_->Applied(alloc6_->Allocate(wanted));
          v.tau_applied = Vector3d(v.tau6_applied[0], v.tau6_applied[1], v.tau6_applied[5]);
          v.tau_applied_z = v.tau6_applied[2];
        }
        Vector6d tau = v.tau6_applied;
        if (s_.disturbance.paper_eq33) {
          const Vector3d w = VehicleModel::Disturbance(t0 + k * h);
          tau[0] += w[0];
          tau[1] += w[1];
          tau[5] += w[2];
        }
        x = model6_->Step(x, tau, h);
      }
      v.state = From6(x);
      continue;
    }
    for (int k = 0; k < substeps_; ++k) {
      v.state = model_.Step(t0 + k * h, v.state, v.tau_applied, h);
    }
  }
  ++step_;
}

}  // namespace shoal
