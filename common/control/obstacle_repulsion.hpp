// SPDX-License-Identifier: Apache-2.0
#pragma once
// Per-drone repulsion from obstacles (beyond the paper; its Algorithm 1 moves
// only the reference, which cannot clear every slot of a wide formation in a
// field of obstacles, nor a moving obstacle).

#include <algorithm>
#include <span>

#include "control/measurement.hpp"
#include "control/params.hpp"
#include "model/types.hpp"

namespace shoal {

/// Force on drone i from the sonar contacts o, in i's body frame (N, N, yaw 0):
///   u_OA = − Σ_o f(ρ_o, ċ_o) n̂_o,   n̂_o = p_io/‖p_io‖,
///   ρ_o = ‖p_io‖ − r_o − clearance           (distance to the clearance ring)
///   ċ_o = max(0, −n̂_o·v_io)                  (speed of approach, m/s)
///   f = gain·(band/ρ − 1) + damping·ċ·(1 − ρ/band)     0 < ρ < band
///   f = 0                                             ρ ≥ band
///   f = kInsideFactor·gain                            ρ ≤ 0 (inside the ring)
/// The first term is a barrier: zero at the band's outer edge, gain at its
/// middle and unbounded at the clearance ring, so it overcomes any bounded
/// formation force before the ring is reached (the thrusters saturate it;
/// the approach-speed term brakes early enough for their limits). With p_io
/// and v_io the obstacle's position and velocity relative to the drone
/// (body frame), a moving obstacle is braked against by its closing speed.
template <typename Contacts>
Vector3d ObstacleRepulsionForce(const Contacts& contacts, const ObstacleRepulsionParams& p) {
  constexpr double kInsideFactor = 1e3;
  Vector3d f = Vector3d::Zero();
  if (!p.enabled) return f;
  for (const ObstacleObservation& o : contacts) {
    const double range = o.p_io_b.norm();
    if (!(range > 1e-9) || !o.v_io_b.allFinite() || !std::isfinite(o.radius)) continue;
    const Vector2d n = o.p_io_b / range;
    const double rho = range - o.radius - p.clearance;
    if (rho >= p.band) continue;
    double push;
    if (rho <= 0.0) {
      push = kInsideFactor * p.gain;
    } else {
      const double approach = std::max(0.0, -n.dot(o.v_io_b));
      push = p.gain * (p.band / rho - 1.0) + p.damping * approach * (1.0 - rho / p.band);
    }
    f.head<2>() -= push * n;
  }
  return f;
}

}  // namespace shoal
