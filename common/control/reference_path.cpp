// SPDX-License-Identifier: Apache-2.0
#include "control/reference_path.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shoal {

ReferencePath::ReferencePath(std::span<const Vector2d> wp, double speed, double radius)
    : speed_(speed) {
  if (wp.size() < 2) throw std::invalid_argument("reference: needs at least 2 waypoints");
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    std::ostringstream m;
    m << "reference: speed_mps = " << speed << " must be finite and positive";
    throw std::invalid_argument(m.str());
  }
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("reference: corner_radius_m must be finite and >= 0");
  for (size_t k = 0; k + 1 < wp.size(); ++k) {
    if (!wp[k].allFinite() || !wp[k + 1].allFinite() || (wp[k + 1] - wp[k]).norm() < 1e-9) {
      std::ostringstream m;
      m << "reference: waypoints " << k << " and " << k + 1 << " must be finite and distinct";
      throw std::invalid_argument(m.str());
    }
  }
  // Trim length at each inner corner: t_k = R tan(θ_k/2), limited to half of
  // each adjacent segment.
  const size_t n = wp.size();
  std::vector<double> trim(n, 0.0), turn(n, 0.0), r_used(n, 0.0);
  for (size_t k = 1; k + 1 < n; ++k) {
    const Vector2d a = (wp[k] - wp[k - 1]).normalized(), b = (wp[k + 1] - wp[k]).normalized();
    const double th = WrapAngle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()));
    turn[k] = th;
    if (std::abs(th) < 1e-9 || radius == 0.0) continue;
    const double lim = 0.5 * std::min((wp[k] - wp[k - 1]).norm(), (wp[k + 1] - wp[k]).norm());
    const double t = std::min(radius * std::tan(std::abs(th) / 2), lim);
    trim[k] = t;
    r_used[k] = t / std::tan(std::abs(th) / 2);
  }
  double s = 0.0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const Vector2d d = wp[k + 1] - wp[k];
    const double psi = std::atan2(d.y(), d.x());
    const Vector2d u = d.normalized();
    const double start = (k == 0 ? 0.0 : trim[k]);
    const double stop = d.norm() - trim[k + 1];
    pieces_.push_back({s, stop - start, wp[k] + start * u, psi, 0.0});
    s += stop - start;
    if (k + 1 < n - 1 && trim[k + 1] > 0.0) {
      const double kap = (turn[k + 1] > 0 ? 1.0 : -1.0) / r_used[k + 1];
      const double len = std::abs(turn[k + 1]) * r_used[k + 1];
      pieces_.push_back({s, len, wp[k] + stop * u, psi, kap});
      s += len;
    }
  }
  total_ = s;
}

void ReferencePath::Geometry(double s, Vector2d& p, double& psi, double& kappa) const {
  s = std::clamp(s, 0.0, total_);
  // Pieces are few (2 per waypoint): a linear scan is cheaper than a search.
  const Piece* pc = &pieces_.back();
  for (const Piece& q : pieces_) {
    if (s <= q.s0 + q.len) {
      pc = &q;
      break;
    }
  }
  const double ds = s - pc->s0;
  if (pc->kappa == 0.0) {
    p = pc->p0 + ds * Vector2d(std::cos(pc->psi0), std::sin(pc->psi0));
    psi = pc->psi0;
    kappa = 0.0;
    return;
  }
  // Arc: heading psi0 + κ ds; position by exact integration of the tangent.
  const double k = pc->kappa;
  psi = pc->psi0 + k * ds;
  p = pc->p0 + Vector2d(std::sin(psi) - std::sin(pc->psi0), std::cos(pc->psi0) - std::cos(psi)) / k;
  psi = WrapAngle(psi);
  kappa = k;
}

ReferenceState ReferencePath::At(double t) const {
  ReferenceState r;
  const double s = std::clamp(speed_ * t, 0.0, total_);
  double kappa = 0.0;
  Geometry(s, r.p_n, r.psi, kappa);
  r.s = s;
  if (speed_ * t < total_) {
    r.v_n = speed_ * Vector2d(std::cos(r.psi), std::sin(r.psi));
    r.r = speed_ * kappa;
  }
  return r;
}

}  // namespace shoal
