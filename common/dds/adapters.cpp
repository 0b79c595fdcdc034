// SPDX-License-Identifier: Apache-2.0
#include "dds/adapters.hpp"

#include <array>
#include <cstddef>

namespace shoal::dds {
namespace {

// ---------------------------------------------------------------------------
// Domain -> IDL, one part of the Measurement each.

/// A domain count clamped to [0, cap]: kTooManyElements (in `status`) when
/// it had to be.
std::uint32_t ClampCount(int n, int cap, ConvertStatus& status) noexcept {
  if (n < 0 || n > cap) {
    status = ConvertStatus::kTooManyElements;
    return n < 0 ? 0u : static_cast<std::uint32_t>(cap);
  }
  return static_cast<std::uint32_t>(n);
}

/// Fills the first n elements of an IDL sequence with put(element, k),
/// reserving the full IDL bound on first use (no allocation after that). A
/// buffer that cannot be had leaves the sequence empty: kNoMemory.
template <typename Seq, typename Put>
void PackSequence(Seq& seq, std::uint32_t bound, std::uint32_t n, ConvertStatus& status,
                  Put put) noexcept {
  if (auto* buffer = ReserveSequence(seq, bound)) {
    for (std::uint32_t k = 0; k < n; ++k) put(buffer[k], k);
    seq._length = n;
  } else {
    seq._length = 0;
    status = ConvertStatus::kNoMemory;
  }
}

/// Own state: compass heading (rad), body velocity (m/s, m/s, rad/s), depth
/// and its rate (m, m/s), stamped when the sensors took them (ns).
void PutOwnState(const Measurement& m, shoal_Measurement& out, bool& time_ok) noexcept {
  out.step = m.step;
  out.stamp_ns = NsFromSeconds(m.own_stamp_s, time_ok);
  out.psi = m.psi;
  out.u = m.nu.x();
  out.v = m.nu.y();
  out.r = m.nu.z();
  out.depth = m.depth;
  out.depth_rate = m.depth_rate;
}

/// A camera image of neighbour j: pose and velocity relative to i, body frame
/// (m, rad, m/s, rad/s), depth difference and its rate (m, m/s), when taken (ns).
void PutNeighbour(const NeighbourObservation& o, shoal_Neighbour& nb, bool& time_ok) noexcept {
  nb.id = o.id;
  nb.px = o.p_ij_b.x();
  nb.py = o.p_ij_b.y();
  nb.psi = o.psi_ij;
  nb.vx = o.v_ij_b.x();
  nb.vy = o.v_ij_b.y();
  nb.r = o.r_ij;
  nb.dz = o.dz;
  nb.dz_rate = o.dz_rate;
  nb.stamp_ns = NsFromSeconds(o.stamp_s, time_ok);
}

/// A sonar contact: centre and velocity relative to the drone, body frame
/// (m, m/s), radius (m), and whether it is a vehicle's hull.
void PutObstacle(const ObstacleObservation& o, shoal_Obstacle& ob) noexcept {
  ob.px = o.p_io_b.x();
  ob.py = o.p_io_b.y();
  ob.radius = o.radius;
  ob.vx = o.v_io_b.x();
  ob.vy = o.v_io_b.y();
  ob.hull = o.hull;
}

/// The passage ahead: width and margin (m), distance to the entrance and
/// length (m), axis heading relative to the drone's (rad).
void PutPassage(const PassageObservation& p, shoal_Passage& out) noexcept {
  out.valid = p.valid;
  out.width = p.width;
  out.delta = p.delta;
  out.to_entrance = p.to_entrance;
  out.length = p.length;
  out.axis_psi = p.axis_psi;
}

/// The positioning fix, NED pose (m, m, rad), meaningful when has_fix.
void PutFix(const Measurement& m, shoal_Measurement& out) noexcept {
  out.has_fix = m.has_fix;
  out.fix.x = m.eta.x();
  out.fix.y = m.eta.y();
  out.fix.psi = m.eta.z();
}

/// The reference x_L, NED: pose, velocity, arc length, depth and its rate
/// (m, rad, m/s, rad/s, m, m, m/s), meaningful when has_reference.
void PutReference(const Measurement& m, shoal_Measurement& out) noexcept {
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
}

/// An acoustic message: sender, when sent (ns), its formation-scale command.
void PutAcoustic(const AcousticMessage& a, shoal_Acoustic& ac, bool& time_ok) noexcept {
  ac.from = a.from;
  ac.sent_ns = NsFromSeconds(a.sent_s, time_ok);
  ac.formation_scale = a.formation_scale;
}

// ---------------------------------------------------------------------------
// IDL -> domain, the same parts.

/// A received count, clamped to the domain capacity cap (kTooManyElements
/// when it had to be); 0 for a sequence without a buffer.
int ClampReceived(std::uint32_t n, const void* buffer, int cap, ConvertStatus& status) noexcept {
  if (buffer == nullptr) n = 0;
  if (n > static_cast<std::uint32_t>(cap)) {
    status = ConvertStatus::kTooManyElements;
    return cap;
  }
  return static_cast<int>(n);
}

/// Fills the domain array `dst` from an IDL sequence with get(element, d),
/// at most its capacity; returns the count taken.
template <typename Seq, typename T, std::size_t N, typename Get>
int UnpackSequence(const Seq& seq, std::array<T, N>& dst, ConvertStatus& status, Get get) noexcept {
  const int n = ClampReceived(seq._length, seq._buffer, static_cast<int>(N), status);
  for (int k = 0; k < n; ++k) get(seq._buffer[k], dst[static_cast<std::size_t>(k)]);
  return n;
}

/// Own state (see PutOwnState). The sample time t_s is step ×
/// control_period_s when the period is usable, else the stamp.
void GetOwnState(const shoal_Measurement& in, double control_period_s, Measurement& out) noexcept {
  out.step = in.step;
  out.t_s = control_period_s > 0.0 && std::isfinite(control_period_s)
                ? static_cast<double>(in.step) * control_period_s
                : SecondsFromNs(in.stamp_ns);
  out.own_stamp_s = SecondsFromNs(in.stamp_ns);
  out.psi = in.psi;
  out.nu = Vector3d(in.u, in.v, in.r);
  out.depth = in.depth;
  out.depth_rate = in.depth_rate;
}

/// A camera image of a neighbour (see PutNeighbour).
void GetNeighbour(const shoal_Neighbour& o, NeighbourObservation& d) noexcept {
  d.id = o.id;
  d.p_ij_b = Vector2d(o.px, o.py);
  d.psi_ij = o.psi;
  d.v_ij_b = Vector2d(o.vx, o.vy);
  d.r_ij = o.r;
  d.dz = o.dz;
  d.dz_rate = o.dz_rate;
  d.stamp_s = SecondsFromNs(o.stamp_ns);
}

/// A sonar contact (see PutObstacle).
void GetObstacle(const shoal_Obstacle& o, ObstacleObservation& d) noexcept {
  d.p_io_b = Vector2d(o.px, o.py);
  d.radius = o.radius;
  d.v_io_b = Vector2d(o.vx, o.vy);
  d.hull = o.hull;
}

/// The passage ahead (see PutPassage).
void GetPassage(const shoal_Passage& in, PassageObservation& p) noexcept {
  p.valid = in.valid;
  p.width = in.width;
  p.delta = in.delta;
  p.to_entrance = in.to_entrance;
  p.length = in.length;
  p.axis_psi = in.axis_psi;
}

/// The positioning fix and the reference (see PutFix, PutReference).
void GetFixAndReference(const shoal_Measurement& in, Measurement& out) noexcept {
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
}

/// An acoustic message (see PutAcoustic).
void GetAcoustic(const shoal_Acoustic& a, AcousticMessage& d) noexcept {
  d.from = a.from;
  d.sent_s = SecondsFromNs(a.sent_ns);
  d.formation_scale = a.formation_scale;
}

}  // namespace

ConvertStatus ToIdl(const Measurement& m, std::int32_t drone_id, std::uint64_t run_id,
                    shoal_Measurement& out) noexcept {
  bool time_ok = true;
  // The last finding wins, kBadTime only when there is no other.
  ConvertStatus status = ConvertStatus::kOk;
  out.drone_id = drone_id;
  out.run_id = run_id;
  PutOwnState(m, out, time_ok);

  const std::uint32_t n_nb = ClampCount(m.n_neighbours, kMaxNeighbours, status);
  PackSequence(
      out.neighbours, shoal_MAX_NEIGHBOURS, n_nb, status,
      [&](shoal_Neighbour& nb, std::uint32_t k) { PutNeighbour(m.neighbours[k], nb, time_ok); });
  const std::uint32_t n_ob = ClampCount(m.n_obstacles, kMaxObstacles, status);
  PackSequence(out.obstacles, shoal_MAX_OBSTACLES, n_ob, status,
               [&](shoal_Obstacle& ob, std::uint32_t k) { PutObstacle(m.obstacles[k], ob); });
  PutPassage(m.passage, out.passage);
  PutFix(m, out);
  PutReference(m, out);
  const std::uint32_t n_ac = ClampCount(m.n_acoustic, kMaxAcoustic, status);
  PackSequence(
      out.acoustic, shoal_MAX_ACOUSTIC, n_ac, status,
      [&](shoal_Acoustic& ac, std::uint32_t k) { PutAcoustic(m.acoustic[k], ac, time_ok); });
  const std::uint32_t n_lost = ClampCount(m.n_lost, kMaxLost, status);
  PackSequence(out.lost, shoal_MAX_LOST, n_lost, status,
               [&](std::int32_t& lost, std::uint32_t k) { lost = m.lost[k]; });

  if (status == ConvertStatus::kOk && !time_ok) status = ConvertStatus::kBadTime;
  return status;
}

ConvertStatus FromIdl(const shoal_Measurement& in, double control_period_s,
                      Measurement& out) noexcept {
  ConvertStatus status = ConvertStatus::kOk;
  GetOwnState(in, control_period_s, out);
  out.n_neighbours = UnpackSequence(in.neighbours, out.neighbours, status, GetNeighbour);
  out.n_obstacles = UnpackSequence(in.obstacles, out.obstacles, status, GetObstacle);
  GetPassage(in.passage, out.passage);
  GetFixAndReference(in, out);
  out.n_acoustic = UnpackSequence(in.acoustic, out.acoustic, status, GetAcoustic);
  out.n_lost = UnpackSequence(in.lost, out.lost, status,
                              [](std::int32_t from, int& to) noexcept { to = from; });
  return status;
}

}  // namespace shoal::dds
