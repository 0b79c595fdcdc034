// SPDX-License-Identifier: Apache-2.0
#pragma once
// Projection operator for bounded adaptation (paper eq. 19–22, after
// Lavretsky, Gibson & Annaswamy 2012, arXiv:1112.4232).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace shoal {

/// Convex bound function of eq. 21:
///   f(θ) = (θᵀθ − θ_M²) / (ε θ_M²)
/// f ≤ 0 inside the ball ‖θ‖ ≤ θ_M, f = 1 on ‖θ‖ = θ_M·√(1+ε).
struct ProjectionBound {
  double theta_max = 1.0;  ///< θ_M
  double epsilon = 0.1;    ///< ε_θ

  template <typename V>
  double F(const V& theta) const {
    const double m2 = theta_max * theta_max;
    return (theta.squaredNorm() - m2) / (epsilon * m2);
  }
  /// Radius no trajectory of θ_dot = Pr(θ, y) leaves: θ_M·√(1+ε).
  double OuterRadius() const { return theta_max * std::sqrt(1.0 + epsilon); }
};

/// Eq. 20 for one column: with ∇f = 2θ/(ε θ_M²),
///   Pr(θ, y) = y − ∇f ∇fᵀ y f(θ) / ‖∇f‖²   if f(θ) > 0 and yᵀ∇f > 0
///            = y                           otherwise.
/// Property (eq. 22): (θ − θ*)ᵀ (Pr(θ, y) − y) ≤ 0 for every ‖θ*‖ ≤ θ_M.
template <typename V>
V Project(const V& theta, const V& y, const ProjectionBound& bound) {
  const double f = bound.F(theta);
  if (f <= 0.0) return y;
  // ∇f is parallel to θ: the factor 2/(ε θ_M²) cancels in ∇f∇fᵀ/‖∇f‖².
  const double n2 = theta.squaredNorm();
  const double y_dot = theta.dot(y);
  if (y_dot <= 0.0 || n2 <= 0.0) return y;
  return y - theta * (y_dot * f / n2);
}

/// The same operator for a scalar parameter confined to [lo, hi]: θ = c − mid
/// with θ_M chosen so the outer radius θ_M√(1+ε) is the half-width.
inline double ProjectScalar(double c, double y, double lo, double hi, double epsilon = 0.1) {
  const double mid = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo);
  if (half <= 0.0) return 0.0;
  const ProjectionBound b{half / std::sqrt(1.0 + epsilon), epsilon};
  const double theta = c - mid;
  const double m2 = b.theta_max * b.theta_max;
  const double f = (theta * theta - m2) / (epsilon * m2);
  if (f <= 0.0 || theta * y <= 0.0) return y;
  return y - y * f;  // ∇f∇fᵀ/‖∇f‖² = 1 in one dimension
}

}  // namespace shoal
