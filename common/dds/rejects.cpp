// SPDX-License-Identifier: Apache-2.0
#include "dds/rejects.hpp"

#include <cmath>

namespace shoal::dds {
namespace {

bool Finite(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

bool Within(double v, double limit) { return std::abs(v) <= limit; }

}  // namespace

std::string_view RejectName(Reject reason) {
  switch (reason) {
    case Reject::kSender:
      return "from another drone's partition";
    case Reject::kRunId:
      return "of another run";
    case Reject::kUnknownId:
      return "for an unknown drone id";
    case Reject::kNonFinite:
      return "non-finite";
    case Reject::kOutOfRange:
      return "out of range";
    case Reject::kOversized:
      return "oversized";
  }
  return "?";
}

std::uint64_t RejectCounts::total() const noexcept {
  std::uint64_t n = 0;
  for (std::uint64_t c : counts_) n += c;
  return n;
}

std::string RejectCounts::Text() const {
  std::string out;
  for (int k = 0; k < kRejectReasons; ++k) {
    if (counts_[k] == 0) continue;
    if (!out.empty()) out += ", ";
    out += std::to_string(counts_[k]) + " " + std::string(RejectName(static_cast<Reject>(k)));
  }
  return out.empty() ? "none" : out;
}

std::optional<Reject> CheckMeasurement(const Measurement& m) noexcept {
  if (!Finite({m.t_s, m.own_stamp_s, m.psi, m.nu[0], m.nu[1], m.nu[2], m.depth, m.depth_rate}))
    return Reject::kNonFinite;
  if (!Within(m.nu[0], kMaxSpeedMps) || !Within(m.nu[1], kMaxSpeedMps) ||
      !Within(m.nu[2], kMaxYawRateRadps) || !Within(m.depth, kMaxDistanceM) ||
      !Within(m.depth_rate, kMaxSpeedMps)) {
    return Reject::kOutOfRange;
  }
  for (int k = 0; k < m.n_neighbours; ++k) {
    const NeighbourObservation& o = m.neighbours[static_cast<std::size_t>(k)];
    if (!Finite({o.p_ij_b[0], o.p_ij_b[1], o.psi_ij, o.v_ij_b[0], o.v_ij_b[1], o.r_ij, o.stamp_s,
                 o.dz, o.dz_rate}))
      return Reject::kNonFinite;
    if (!Within(o.p_ij_b[0], kMaxDistanceM) || !Within(o.p_ij_b[1], kMaxDistanceM) ||
        !Within(o.dz, kMaxDistanceM) || !Within(o.dz_rate, 2 * kMaxSpeedMps) ||
        !Within(o.v_ij_b[0], 2 * kMaxSpeedMps) || !Within(o.v_ij_b[1], 2 * kMaxSpeedMps) ||
        !Within(o.r_ij, 2 * kMaxYawRateRadps)) {
      return Reject::kOutOfRange;
    }
  }
  for (int k = 0; k < m.n_obstacles; ++k) {
    const ObstacleObservation& o = m.obstacles[static_cast<std::size_t>(k)];
    if (!Finite({o.p_io_b[0], o.p_io_b[1], o.radius, o.v_io_b[0], o.v_io_b[1]}))
      return Reject::kNonFinite;
    if (!Within(o.p_io_b[0], kMaxDistanceM) || !Within(o.p_io_b[1], kMaxDistanceM) ||
        !Within(o.v_io_b[0], 2 * kMaxSpeedMps) || !Within(o.v_io_b[1], 2 * kMaxSpeedMps) ||
        !(o.radius >= 0.0) || o.radius > kMaxDistanceM) {
      return Reject::kOutOfRange;
    }
  }
  const PassageObservation& ps = m.passage;
  if (ps.valid) {
    if (!Finite({ps.width, ps.delta, ps.to_entrance, ps.length, ps.axis_psi}))
      return Reject::kNonFinite;
    if (!(ps.width > 0.0) || !(ps.delta >= 0.0) || !(ps.length >= 0.0)) return Reject::kOutOfRange;
  }
  if (m.has_fix) {
    if (!Finite({m.eta[0], m.eta[1], m.eta[2]})) return Reject::kNonFinite;
    if (!Within(m.eta[0], kMaxDistanceM) || !Within(m.eta[1], kMaxDistanceM))
      return Reject::kOutOfRange;
  }
  if (m.has_reference) {
    const ReferenceState& r = m.reference;
    if (!Finite({r.p_n[0], r.p_n[1], r.psi, r.v_n[0], r.v_n[1], r.r, r.s, r.z, r.z_rate}))
      return Reject::kNonFinite;
    if (!Within(r.v_n[0], kMaxSpeedMps) || !Within(r.v_n[1], kMaxSpeedMps) ||
        !Within(r.z, kMaxDistanceM) || !Within(r.z_rate, kMaxSpeedMps) ||
        !Within(r.r, kMaxYawRateRadps)) {
      return Reject::kOutOfRange;
    }
  }
  for (int k = 0; k < m.n_acoustic; ++k) {
    const AcousticMessage& a = m.acoustic[static_cast<std::size_t>(k)];
    if (!Finite({a.sent_s, a.formation_scale})) return Reject::kNonFinite;
    if (!(a.formation_scale > 0.0 && a.formation_scale <= 1.0)) return Reject::kOutOfRange;
  }
  for (int k = 0; k < m.n_lost; ++k)
    if (m.lost[static_cast<std::size_t>(k)] < 1) return Reject::kOutOfRange;
  return std::nullopt;
}

std::optional<Reject> CheckCommand(const shoal_ThrustCommand& c, std::uint64_t step) noexcept {
  if (!Finite({c.tau_x, c.tau_y, c.tau_n, c.tau_z})) return Reject::kNonFinite;
  if (c.step > step) return Reject::kOutOfRange;
  return std::nullopt;
}

std::optional<Reject> CheckAcoustic(const shoal_AcousticOut& a) noexcept {
  if (!std::isfinite(a.formation_scale)) return Reject::kNonFinite;
  if (!(a.formation_scale > 0.0 && a.formation_scale <= 1.0)) return Reject::kOutOfRange;
  return std::nullopt;
}

std::optional<Reject> CheckTelemetry(const shoal_DroneTelemetry& t) noexcept {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(t.tau[k])) return Reject::kNonFinite;
  if (!Finite({t.c, t.w_norm, t.s_robust, t.formation_scale, t.tau_z})) return Reject::kNonFinite;
  if (!(t.formation_scale > 0.0 && t.formation_scale <= 1.0)) return Reject::kOutOfRange;
  return std::nullopt;
}

std::optional<Reject> CheckRecorderStatus(const shoal_RecorderStatus& r,
                                          std::uint64_t published) noexcept {
  if (r.recorded_steps > published) return Reject::kOutOfRange;
  return std::nullopt;
}

}  // namespace shoal::dds
