// SPDX-License-Identifier: Apache-2.0
#pragma once
// Depth (heave) control of a 6-DOF vehicle in formation (beyond the paper,
// which names 6-DOF with depth control as future work): the consensus law of
// eq. 12–13 applied to the vertical axis alone. Roll and pitch are not part
// of the formation law; the vehicle's autopilot keeps them level
// (scenario `attitude`, applied by the plant's vehicle model).

#include <cmath>
#include <span>
#include <vector>

#include "control/formation.hpp"
#include "model/types.hpp"

namespace shoal {

/// One depth change of the reference: from at_s on, the depth moves to to_m
/// over duration_s along the quintic time law of the formation changes
/// (SmoothStep5: no jump in depth, rate or acceleration).
struct DepthChange {
  double at_s = 0.0;         ///< run time (s)
  double to_m = 0.0;         ///< NED z (m, positive down)
  double duration_s = 30.0;  ///< s, >= 0
};

/// Depth of the reference over the run: initial_m, then each change in turn
/// (changes in increasing at_s, not overlapping; checked by the scenario).
struct DepthProfile {
  double initial_m = 0.0;
  std::vector<DepthChange> changes;

  /// z(t) (m) and ż(t) (m/s). No allocation, no throw.
  void At(double t_s, double& z, double& z_rate) const {
    z = initial_m;
    z_rate = 0.0;
    for (const DepthChange& c : changes) {
      if (!(t_s >= c.at_s)) break;
      const double from = z;
      if (c.duration_s <= 0.0 || t_s >= c.at_s + c.duration_s) {
        z = c.to_m;
        z_rate = 0.0;
        continue;
      }
      const double tau = (t_s - c.at_s) / c.duration_s;
      z = from + SmoothStep5(tau) * (c.to_m - from);
      z_rate = SmoothStep5Rate(tau) * (c.to_m - from) / c.duration_s;
      break;
    }
  }
};

/// One term of the vertical consensus sum: depth and depth rate of j (or of
/// the reference) relative to i, and j's depth offset.
struct HeaveLink {
  double a = 1.0;        ///< a_ij (a_iL for the reference)
  double dz = 0.0;       ///< z_j − z_i, NED (m, positive down)
  double dz_rate = 0.0;  ///< ż_j − ż_i (m/s)
  double delta_j = 0.0;  ///< δz_j (m); zero for the reference
};

/// LQR gains of the vertical double integrator m_z·z̈ = Z with state (e_z, ė_z),
/// Q = diag(q_z, q_w), R = 1 — the Riccati design of eq. 15 on one axis, in
/// closed form: P = [[.., m√q_z], [m√q_z, m√(2m√q_z + q_w)]] and
///   K = BᵀP = (√q_z, √(2·m_z·√q_z + q_w)).
/// With the paper's Q = I and the BlueROV2 Heavy's m_z = m + Z_ẇ = 32.2 kg:
/// K = (1, 8.09), a damping ratio of 0.71.
struct HeaveGains {
  double k_z = 1.0;  ///< N/m
  double k_w = 1.0;  ///< N·s/m
};
inline HeaveGains ComputeHeaveGains(double mass_z, double q_z, double q_w) {
  return {std::sqrt(q_z), std::sqrt(2.0 * mass_z * std::sqrt(q_z) + q_w)};
}

/// The vertical consensus error (eq. 12 on the z axis):
///   e_z = Σ a (−(z_j − z_i) + δz_j − δz_i),   e_ż = Σ a (−(ż_j − ż_i))
/// and the heave force (N, body z, positive down):
///   Z = −(k_z·e_z + k_w·e_ż) + g_z,   g_z = −(W − B)
/// with g_z the restoring force of a level vehicle ([Fossen 2021] eq. 4.6,
/// M·ν̇ + … + g(η) = τ), fed forward so the vehicle hovers with e = 0;
/// W − B > 0 for a vehicle that sinks, whose Z then pushes up (negative). The force is applied
/// along the body z axis, which is the NED vertical while roll and pitch stay small.
struct HeaveOutput {
  double tau_z = 0.0;  ///< N
  double e_z = 0.0;    ///< m
  double e_w = 0.0;    ///< m/s
};
inline HeaveOutput HeaveForce(double delta_i, std::span<const HeaveLink> links, const HeaveGains& k,
                              double net_weight_n) {
  HeaveOutput out;
  for (const HeaveLink& l : links) {
    out.e_z += l.a * (-l.dz + l.delta_j - delta_i);
    out.e_w += l.a * (-l.dz_rate);
  }
  out.tau_z = -(k.k_z * out.e_z + k.k_w * out.e_w) - net_weight_n;  // net_weight_n = W − B
  return out;
}

}  // namespace shoal
