// SPDX-License-Identifier: Apache-2.0
#pragma once
// Repulsive potential between vehicles (paper eq. 26–27, after Mondal et al.
// 2017).

#include <cmath>
#include <numbers>

#include "control/params.hpp"
#include "model/types.hpp"

namespace shoal {

/// phi(d) of eq. 26 (negative = repulsive, units 1/m):
///   −d / (σ + d²)                                          0 < d < d_in
///   −d / (2(σ + d²)) · [1 + cos(π (d − d_in)/(D_out − d_in))]   d_in ≤ d ≤ D_out
///   0                                                       otherwise
/// Continuous at d_in (cos 0 = 1) and at D_out (cos π = −1).
inline double RepulsionPhi(double d, double d_in, double d_out, double sigma) {
  if (!(d > 0.0) || d > d_out) return 0.0;
  const double base = -d / (sigma + d * d);
  if (d < d_in) return base;
  return 0.5 * base * (1.0 + std::cos(std::numbers::pi * (d - d_in) / (d_out - d_in)));
}

/// ψ_c(d) = ∫_{D_out}^{d} phi(s) ds (eq. 26), by composite Simpson's rule
/// (for tests and plots; the control step uses phi directly).
double RepulsionPotential(double d, double d_in, double d_out, double sigma, int intervals = 2000);

/// u_CA = gain · Σ_j phi(d_ij) (p_j − p_i)/d_ij                       (eq. 27)
/// with p_j − p_i the relative position in i's body frame, so the force is in
/// the body frame too (N, yaw 0). `scale` shrinks the band (d_in, D_out) with
/// the formation (docs/paper.md, "Readings": a 6 m passage spacing is inside D_out = 7 m).
template <typename Positions>
Vector3d CollisionAvoidanceForce(const Positions& p_ij_b, const CollisionAvoidanceParams& p,
                                 double scale) {
  Vector3d f = Vector3d::Zero();
  if (!p.enabled) return f;
  const double d_in = p.d_in * scale, d_out = p.d_out * scale;
  for (const Vector2d& rel : p_ij_b) {
    const double d = rel.norm();
    if (!(d > 1e-9)) continue;
    const double phi = RepulsionPhi(d, d_in, d_out, p.sigma);
    f.head<2>() += (p.gain * phi / d) * rel;
  }
  return f;
}

}  // namespace shoal
