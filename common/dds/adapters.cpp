#include "dds/adapters.hpp"

namespace shoal::dds {

ConvertStatus ToIdl(const Measurement& m, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_Measurement& out) noexcept {
  bool time_ok = true;
  ConvertStatus status = ConvertStatus::kOk;
  auto clamp_count = [&status](int n, int cap) {
    if (n < 0 || n > cap) {
      status = ConvertStatus::kTooManyElements;
      return n < 0 ? 0u : static_cast<std::uint32_t>(cap);
    }
    return static_cast<std::uint32_t>(n);
  };

  out.drone_id = drone_id;
  out.run_id = run_id;
  out.step = m.step;
  out.stamp_ns = NsFromSeconds(m.own_stamp_s, time_ok);
  out.psi = m.psi;
  out.u = m.nu.x();
  out.v = m.nu.y();
  out.r = m.nu.z();
  out.depth = m.depth;
  out.depth_rate = m.depth_rate;

  const std::uint32_t n_nb = clamp_count(m.n_neighbours, kMaxNeighbours);
  if (shoal_Neighbour* nb = ReserveSequence(out.neighbours, shoal_MAX_NEIGHBOURS)) {
    for (std::uint32_t k = 0; k < n_nb; ++k) {
      const NeighbourObservation& o = m.neighbours[k];
      nb[k].id = o.id;
      nb[k].px = o.p_ij_b.x();
      nb[k].py = o.p_ij_b.y();
      nb[k].psi = o.psi_ij;
      nb[k].vx = o.v_ij_b.x();
      nb[k].vy = o.v_ij_b.y();
      nb[k].r = o.r_ij;
      nb[k].dz = o.dz;
      nb[k].dz_rate = o.dz_rate;
      nb[k].stamp_ns = NsFromSeconds(o.stamp_s, time_ok);
    }
    out.neighbours._length = n_nb;
  } else {
    out.neighbours._length = 0;
    status = ConvertStatus::kNoMemory;
  }

  const std::uint32_t n_ob = clamp_count(m.n_obstacles, kMaxObstacles);
  if (shoal_Obstacle* ob = ReserveSequence(out.obstacles, shoal_MAX_OBSTACLES)) {
    for (std::uint32_t k = 0; k < n_ob; ++k) {
      ob[k].px = m.obstacles[k].p_io_b.x();
      ob[k].py = m.obstacles[k].p_io_b.y();
      ob[k].radius = m.obstacles[k].radius;
      ob[k].vx = m.obstacles[k].v_io_b.x();
      ob[k].vy = m.obstacles[k].v_io_b.y();
      ob[k].hull = m.obstacles[k].hull;
    }
    out.obstacles._length = n_ob;
  } else {
    out.obstacles._length = 0;
    status = ConvertStatus::kNoMemory;
  }

  out.passage.valid = m.passage.valid;
  out.passage.width = m.passage.width;
  out.passage.delta = m.passage.delta;
  out.passage.to_entrance = m.passage.to_entrance;
  out.passage.length = m.passage.length;
  out.passage.axis_psi = m.passage.axis_psi;

  out.has_fix = m.has_fix;
  out.fix.x = m.eta.x();
  out.fix.y = m.eta.y();
  out.fix.psi = m.eta.z();

  out.has_reference = m.has_reference;
  out.reference.x = m.reference.p_n.x();
  out.reference.y = m.reference.p_n.y();
  out.reference.psi = m.reference.psi;
  out.reference.vx = m.reference.v_n.x();
  out.reference.vy = m.reference.v_n.y();
  out.reference.r = m.reference.r;
  out.reference.s = m.reference.s;
  out.reference.z = m.reference.z;
  out.reference.z_rate = m.reference.z_rate;

  const std::uint32_t n_ac = clamp_count(m.n_acoustic, kMaxAcoustic);
  if (shoal_Acoustic* ac = ReserveSequence(out.acoustic, shoal_MAX_ACOUSTIC)) {
    for (std::uint32_t k = 0; k < n_ac; ++k) {
      ac[k].from = m.acoustic[k].from;
      ac[k].sent_ns = NsFromSeconds(m.acoustic[k].sent_s, time_ok);
      ac[k].formation_scale = m.acoustic[k].formation_scale;
    }
    out.acoustic._length = n_ac;
  } else {
    out.acoustic._length = 0;
    status = ConvertStatus::kNoMemory;
  }

  const std::uint32_t n_lost = clamp_count(m.n_lost, kMaxLost);
  if (std::int32_t* lost = ReserveSequence(out.lost, shoal_MAX_LOST)) {
    for (std::uint32_t k = 0; k < n_lost; ++k) lost[k] = m.lost[k];
    out.lost._length = n_lost;
  } else {
    out.lost._length = 0;
    status = ConvertStatus::kNoMemory;
  }

  if (status == ConvertStatus::kOk && !time_ok) status = ConvertStatus::kBadTime;
  return status;
}

ConvertStatus FromIdl(const shoal_Measurement& in, double control_period_s,
                      Measurement& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  auto clamp_count = [&status](std::uint32_t n, const void* buffer, int cap) {
    if (buffer == nullptr) n = 0;
    if (n > static_cast<std::uint32_t>(cap)) {
      status = ConvertStatus::kTooManyElements;
      return cap;
    }
    return static_cast<int>(n);
  };

  out.step = in.step;
  out.t_s = control_period_s > 0.0 && std::isfinite(control_period_s)
                ? static_cast<double>(in.step) * control_period_s
                : SecondsFromNs(in.stamp_ns);
  out.own_stamp_s = SecondsFromNs(in.stamp_ns);
  out.psi = in.psi;
  out.nu = Vector3d(in.u, in.v, in.r);
  out.depth = in.depth;
  out.depth_rate = in.depth_rate;

  out.n_neighbours = clamp_count(in.neighbours._length, in.neighbours._buffer, kMaxNeighbours);
  for (int k = 0; k < out.n_neighbours; ++k) {
    const shoal_Neighbour& o = in.neighbours._buffer[k];
    NeighbourObservation& d = out.neighbours[static_cast<std::size_t>(k)];
    d.id = o.id;
    d.p_ij_b = Vector2d(o.px, o.py);
    d.psi_ij = o.psi;
    d.v_ij_b = Vector2d(o.vx, o.vy);
    d.r_ij = o.r;
    d.dz = o.dz;
    d.dz_rate = o.dz_rate;
    d.stamp_s = SecondsFromNs(o.stamp_ns);
  }

  out.n_obstacles = clamp_count(in.obstacles._length, in.obstacles._buffer, kMaxObstacles);
  for (int k = 0; k < out.n_obstacles; ++k) {
    const shoal_Obstacle& o = in.obstacles._buffer[k];
    ObstacleObservation& d = out.obstacles[static_cast<std::size_t>(k)];
    d.p_io_b = Vector2d(o.px, o.py);
    d.radius = o.radius;
    d.v_io_b = Vector2d(o.vx, o.vy);
    d.hull = o.hull;
  }

  out.passage.valid = in.passage.valid;
  out.passage.width = in.passage.width;
  out.passage.delta = in.passage.delta;
  out.passage.to_entrance = in.passage.to_entrance;
  out.passage.length = in.passage.length;
  out.passage.axis_psi = in.passage.axis_psi;

  out.has_fix = in.has_fix;
  out.eta = Vector3d(in.fix.x, in.fix.y, in.fix.psi);

  out.has_reference = in.has_reference;
  out.reference.p_n = Vector2d(in.reference.x, in.reference.y);
  out.reference.psi = in.reference.psi;
  out.reference.v_n = Vector2d(in.reference.vx, in.reference.vy);
  out.reference.r = in.reference.r;
  out.reference.s = in.reference.s;
  out.reference.z = in.reference.z;
  out.reference.z_rate = in.reference.z_rate;

  out.n_acoustic = clamp_count(in.acoustic._length, in.acoustic._buffer, kMaxAcoustic);
  for (int k = 0; k < out.n_acoustic; ++k) {
    const shoal_Acoustic& a = in.acoustic._buffer[k];
    AcousticMessage& d = out.acoustic[static_cast<std::size_t>(k)];
    d.from = a.from;
    d.sent_s = SecondsFromNs(a.sent_ns);
    d.formation_scale = a.formation_scale;
  }

  out.n_lost = clamp_count(in.lost._length, in.lost._buffer, kMaxLost);
  for (int k = 0; k < out.n_lost; ++k) out.lost[static_cast<std::size_t>(k)] = in.lost._buffer[k];
  return status;
}

}  // namespace shoal::dds
