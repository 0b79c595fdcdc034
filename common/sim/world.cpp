#include "sim/world.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace shoal {
namespace {

VehicleParams VehicleFor(const Scenario& s) {
  VehicleParams p = s.vehicle;
  p.unmodelled_dynamics = s.disturbance.paper_eq33;
  p.disturbance = s.disturbance.paper_eq33;
  p.current_ned = s.disturbance.current;
  return p;
}

}  // namespace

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
    truth_.push_back(t);
  }
  for (const VehicleSpec& v : s.vehicles) {
    std::vector<int> idx;
    for (int j : s.Senses(v.id)) idx.push_back(IndexOf(j));
    senses_idx_.push_back(idx);
    has_fix_.push_back(s.SensesReference(v.id));
  }
  inbox_.resize(truth_.size());
}

int World::IndexOf(int id) const {
  for (size_t k = 0; k < truth_.size(); ++k)
    if (truth_[k].id == id) return static_cast<int>(k);
  return -1;
}

void World::Measure(int i, Measurement& m) {
  const VehicleState& me = truth_[i].state;
  const double t = time();
  m = Measurement{};
  m.step = step_;
  m.t_s = t;
  m.psi = me.eta[2];
  m.nu = me.nu;

  const Matrix2d rt = Rot2(me.eta[2]).transpose();
  const Vector2d p_i = me.eta.head<2>();
  const Vector2d v_i = Rot2(me.eta[2]) * me.nu.head<2>();
  const CameraSpec& cam = s_.sensors.camera;

  // Sensor clocks tick in integer nanoseconds (as the wire does), so a stamp
  // means the same double in every process.
  const double stamp = static_cast<double>(std::llround(t * 1e9)) / 1e9;
  if (IsCameraStep()) {
    const double half_fov = 0.5 * cam.fov_deg * std::numbers::pi / 180.0;
    for (int j : senses_idx_[i]) {
      const VehicleState& other = truth_[j].state;
      const Vector2d rel_b = rt * (other.eta.head<2>() - p_i);
      const double range = rel_b.norm();
      const double bearing = std::atan2(rel_b.y(), rel_b.x());
      if (range > cam.range_m || (cam.fov_deg < 360.0 && std::abs(bearing) > half_fov)) continue;
      if (m.n_neighbours >= kMaxNeighbours) break;
      NeighbourObservation& o = m.neighbours[m.n_neighbours++];
      o.id = truth_[j].id;
      o.stamp_s = stamp;
      const Vector2d v_j = Rot2(other.eta[2]) * other.nu.head<2>();
      o.p_ij_b = rel_b;
      o.psi_ij = WrapAngle(other.eta[2] - me.eta[2]);
      o.v_ij_b = rt * (v_j - v_i);
      o.r_ij = other.nu[2] - me.nu[2];
      // Noise is drawn in a fixed order (vehicle, neighbour, component) so a
      // run is reproducible from its seed.
      if (cam.noise_pos_m > 0.0) {
        o.p_ij_b += cam.noise_pos_m * Vector2d(normal_(rng_), normal_(rng_));
      }
      if (cam.noise_psi_rad > 0.0) o.psi_ij = WrapAngle(o.psi_ij + cam.noise_psi_rad * normal_(rng_));
      if (cam.noise_vel_mps > 0.0) {
        o.v_ij_b += cam.noise_vel_mps * Vector2d(normal_(rng_), normal_(rng_));
      }
    }
  }

  for (const ObstacleSpec& ob : s_.obstacles) {
    const Vector2d rel = ob.center - p_i;
    if (rel.norm() > s_.sensors.sonar_range_m || m.n_obstacles >= kMaxObstacles) continue;
    ObstacleObservation& o = m.obstacles[m.n_obstacles++];
    o.p_io_b = rt * rel;
    o.radius = ob.radius;
  }

  // The passage ahead: nearest one whose axis the vehicle is on and roughly
  // aligned with (within 60°).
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
      m.passage = {true, ps.width, ps.delta, -u, len};
    }
  }

  if (has_fix_[i]) {
    m.has_fix = true;
    m.eta = me.eta;
    m.has_reference = true;
    m.reference = path_.At(t);
  }

  for (const AcousticMessage& a : inbox_[i]) {
    if (m.n_acoustic >= kMaxAcoustic) break;
    m.acoustic[m.n_acoustic++] = a;
  }
  inbox_[i].clear();
}

bool World::SetCommand(int i, const Vector3d& tau) {
  const bool ok = tau.allFinite();
  truth_[i].tau_cmd = ok ? tau : Vector3d::Zero();
  truth_[i].tau_applied = model_.Saturate(truth_[i].tau_cmd);
  return ok;
}

void World::SendAcoustic(int i, const AcousticMessage& msg) {
  const Vector2d p = truth_[i].state.eta.head<2>();
  for (size_t j = 0; j < truth_.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    if ((truth_[j].state.eta.head<2>() - p).norm() > acoustic_range_m_) continue;
    inbox_[j].push_back(msg);
  }
}

void World::Advance() {
  const double h = s_.rates.integration_step_s;
  const double t0 = time();
  for (VehicleTruth& v : truth_) {
    for (int k = 0; k < substeps_; ++k) {
      v.state = model_.Step(t0 + k * h, v.state, v.tau_applied, h);
    }
  }
  ++step_;
}

}  // namespace shoal
