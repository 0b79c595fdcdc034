#pragma once
// Time-varying formation δ(t) and passage capping (paper eq. 29–30).

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "model/types.hpp"

namespace shoal {

/// Largest pairwise distance ‖δ_i − δ_j‖ of a set of offsets (m).
double MaxPairwiseDistance(std::span<const Vector2d> offsets);

/// Eq. 30 for a whole formation: every desired distance δ_ij must stay below
/// h − Δ inside a narrow area. shoal caps by one uniform scale, so the shape
/// is kept and the largest pair equals h − Δ:
///   scale = min(1, (h − Δ) / max_ij ‖δ_i − δ_j‖)
/// Returns 1 when the formation already fits, and for degenerate input.
double PassageScale(std::span<const Vector2d> offsets, double width_h, double delta);

/// δ(t) = scale(t)·δ_nominal (eq. 29): the scale follows its target at a
/// bounded rate, so offsets change smoothly, never by a jump.
class FormationScale {
 public:
  explicit FormationScale(double rate_per_s) : rate_(rate_per_s) {}
  /// A non-finite target is ignored (the current target stays).
  void set_target(double target) {
    if (std::isfinite(target)) target_ = std::clamp(target, 1e-3, 1.0);
  }
  double target() const { return target_; }
  double value() const { return value_; }
  void Update(double dt) {
    const double step = rate_ * dt;
    value_ += std::clamp(target_ - value_, -step, step);
  }

 private:
  double rate_;
  double target_ = 1.0;
  double value_ = 1.0;
};

}  // namespace shoal
