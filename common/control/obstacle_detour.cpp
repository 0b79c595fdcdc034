// SPDX-License-Identifier: Apache-2.0
#include "control/obstacle_detour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shoal {
namespace {

constexpr double kSampleStep = 0.1;  // m of arc length between geometric checks
constexpr double kMaxShift = 30.0;   // m
constexpr double kShiftStep = 0.1;   // m

Vector2d Starboard(double psi) { return {-std::sin(psi), std::cos(psi)}; }

Vector2d DetouredPoint(const ReferencePath& path, const Detour& d, double s) {
  Vector2d p;
  double psi, kappa, o, d1, d2;
  path.Geometry(s, p, psi, kappa);
  d.Offset(s, o, d1, d2);
  return p + o * Starboard(psi);
}

double MinDistance(const ReferencePath& path, const Detour& d, double s0, double s1,
                   std::span<const Vector2d> slots, const Vector2d& obstacle) {
  double m = std::numeric_limits<double>::infinity();
  for (double s = s0; s <= s1 + 1e-12; s += kSampleStep) {
    const Vector2d p = DetouredPoint(path, d, s);
    for (const Vector2d& slot : slots) m = std::min(m, (p + slot - obstacle).norm());
  }
  return m;
}

}  // namespace

void Detour::Offset(double s, double& o, double& d1, double& d2) const {
  o = d1 = d2 = 0.0;
  if (!active || s <= s_begin || s >= s_end) return;
  if (s >= s_full && s <= s_release) {
    o = shift;
    return;
  }
  const bool out = s < s_full;
  const double len = out ? s_full - s_begin : s_end - s_release;
  if (len <= 0.0) {
    o = shift;
    return;
  }
  const double u = out ? (s - s_begin) / len : (s_end - s) / len;
  const double sign = out ? 1.0 : -1.0;  // du/ds
  o = shift * u * u * (3.0 - 2.0 * u);
  d1 = sign * shift * 6.0 * u * (1.0 - u) / len;
  d2 = shift * (6.0 - 12.0 * u) / (len * len);
}

ReferenceState ApplyDetour(const ReferenceState& nom, const Detour& d) {
  if (!d.active) return nom;
  double o, d1, d2;
  d.Offset(nom.s, o, d1, d2);
  if (o == 0.0 && d1 == 0.0) return nom;
  const double speed = nom.v_n.norm();
  const double kappa = speed > 1e-9 ? nom.r / speed : 0.0;
  const double a = 1.0 - o * kappa;
  ReferenceState m = nom;
  m.p_n = nom.p_n + o * Starboard(nom.psi);
  const double turn = std::atan2(d1, a);
  m.psi = WrapAngle(nom.psi + turn);
  const Vector2d t(std::cos(nom.psi), std::sin(nom.psi));
  m.v_n = speed * (a * t + d1 * Starboard(nom.psi));
  m.r = speed * (kappa + (a * d2 + kappa * d1 * d1) / (a * a + d1 * d1));
  return m;
}

double MinSlotDistance(const ReferencePath& path, const Detour& d, double s_from, double s_to,
                       std::span<const Vector2d> slots, const Vector2d& obstacle) {
  return MinDistance(path, d, s_from, s_to, slots, obstacle);
}

Detour PlanDetour(const ReferencePath& path, double s_now, std::span<const Vector2d> slots,
                  const Vector2d& obstacle, double radius, const ObstacleAvoidanceParams& p) {
  const double need = radius + p.clearance;
  // 1. Where along the path does some slot come too close?
  double s_a = std::numeric_limits<double>::infinity(), s_b = -s_a;
  for (double s = s_now; s <= path.length() + 1e-12; s += kSampleStep) {
    Vector2d q;
    double psi, kappa;
    path.Geometry(s, q, psi, kappa);
    for (const Vector2d& slot : slots) {
      if ((q + slot - obstacle).norm() < need) {
        s_a = std::min(s_a, s);
        s_b = std::max(s_b, s);
      }
    }
  }
  if (!(s_b >= s_a)) return Detour{};  // none

  // 2. Smallest shift (either side) whose plateau clears, then 3. ramps; widen
  //    the plateau until the ramps clear too.
  for (int widen = 0; widen < 40; ++widen) {
    const double a = s_a - 0.5 * widen, b = s_b + 0.5 * widen;
    Detour best;
    const double max_shift = std::min(kMaxShift, p.max_shift);
    for (double h = kShiftStep; h <= max_shift + 1e-9 && !best.active; h += kShiftStep) {
      for (double side : {1.0, -1.0}) {
        Detour d;
        d.active = true;
        d.shift = side * h;
        d.obstacle = obstacle;
        d.s_full = std::max(a, s_now);
        d.s_begin = std::max(s_now, d.s_full - p.ramp_length);
        d.s_release = std::max(b, d.s_full);
        d.s_end = d.s_release + p.ramp_length;
        if (MinDistance(path, d, d.s_full, d.s_release, slots, obstacle) >= need) {
          best = d;
          break;
        }
      }
    }
    if (!best.active) return Detour{};  // none
    if (MinDistance(path, best, s_now, best.s_end + p.ramp_length, slots, obstacle) >= need) {
      return best;
    }
  }
  return Detour{};  // none
}

}  // namespace shoal
