// SPDX-License-Identifier: Apache-2.0
#pragma once
// Obstacle detour of the reference (paper Algorithm 1, Figure 4).

#include <span>

#include "control/measurement.hpp"
#include "control/params.hpp"
#include "control/reference_path.hpp"
#include "model/types.hpp"

namespace shoal {

/// A lateral offset o(s) of the reference, as a function of the nominal arc
/// length s, made of two cubic Bézier ramps joined by a plateau:
///   ramp out  [s_begin, s_full]:   A0 = (s_begin, 0), A1 = (s_begin + L/3, 0),
///                                  A2 = (s_begin + 2L/3, h), A3 = (s_full, h)
///   plateau   [s_full, s_release]: o = h
///   ramp back [s_release, s_end]:  the mirror image.
/// With the along-track control points equally spaced the Bézier's abscissa is
/// linear in its parameter u, so o = h(3u² − 2u³), u = (s − s_begin)/L: the
/// curve leaves the path tangentially at A0 (A1 lies on the path) and meets the
/// shifted line tangentially at A3 (A2 lies on it). h > 0 shifts to starboard.
struct Detour {
  bool active = false;
  double s_begin = 0, s_full = 0, s_release = 0, s_end = 0;
  double shift = 0;                      ///< h (m), + starboard of the nominal path
  Vector2d obstacle = Vector2d::Zero();  ///< the obstacle it avoids, NED (m)

  /// o(s), do/ds and d²o/ds²; zero outside [s_begin, s_end].
  void Offset(double s, double& o, double& d1, double& d2) const;
};

/// Applies a detour to the nominal reference state (position, heading, speed
/// and heading rate). With n = (−sin ψ, cos ψ) the starboard normal and κ the
/// path curvature (r / speed):
///   p_m = p + o n,  dp_m/ds = (1 − oκ) t + o' n,
///   ψ_m = ψ + atan2(o', 1 − oκ),  ψ̇_m = ṡ (κ + ((1 − oκ) o'' + κ o'²)/((1 − oκ)² + o'²)).
ReferenceState ApplyDetour(const ReferenceState& nominal, const Detour& d);

/// Plans a detour (Algorithm 1) for the whole formation: every slot
/// p(s) + δ_k + o(s) n(s) must stay at least radius + clearance from the
/// obstacle centre along the path ahead of s_now. Picks the smaller shift of
/// the two sides that clears, a plateau covering every slot's conflict, and
/// ramps of ramp_length (shortened if the conflict is closer than that).
/// Returns an inactive Detour when the nominal path already clears, or when no
/// shift up to 30 m clears.
Detour PlanDetour(const ReferencePath& path, double s_now, std::span<const Vector2d> slots,
                  const Vector2d& obstacle, double radius, const ObstacleAvoidanceParams& p);

/// Smallest distance from any slot to the obstacle centre along a reference
/// with the detour applied, for s in [s_from, s_to] (for checks and tests).
double MinSlotDistance(const ReferencePath& path, const Detour& d, double s_from, double s_to,
                       std::span<const Vector2d> slots, const Vector2d& obstacle);

}  // namespace shoal
