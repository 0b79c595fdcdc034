// SPDX-License-Identifier: Apache-2.0
#pragma once
// The time-varying formation δ(t) (paper eq. 29) and its cap in a narrow
// area (eq. 30), generalised from the paper's fixed triangle: the schedule
// of shape changes with its quintic blend, the passage scale that follows
// its target at a bounded rate, and the caps that fit a formation into a
// passage. The shapes themselves (ShapeSlots) and the slot assignment
// between them (AssignSlots) are control/shapes.hpp.
//
// Frames and units: an offset δ_k is a 2-D NED vector (x north, y east,
// metres), fixed in the world frame (control/shapes.hpp); times are run
// time (s); a scale is dimensionless, in (0, 1].

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "model/types.hpp"

namespace shoal {

// --- δ(t): the schedule of shapes and the passage scale (eq. 29) -----------

/// Quintic smoothstep s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1]: s(0) = 0,
/// s(1) = 1, with zero first and second derivative at both ends (C² when
/// clamped). τ < 0 (and NaN) gives 0, τ > 1 gives 1.
double SmoothStep5(double tau);
/// ds/dτ = 30τ²(1 − τ)² on [0, 1]; 0 outside (and for NaN).
double SmoothStep5Rate(double tau);

/// One change of formation: starting at at_s, the offsets blend from the
/// previous ones to `offsets` over duration_s, reaching them at
/// at_s + duration_s.
struct FormationStage {
  double at_s = 0.0;              ///< start of the transition (s, run time)
  double duration_s = 0.0;        ///< transition length (s), >= 0; 0 = a jump at at_s
  std::vector<Vector2d> offsets;  ///< δ_k per vehicle index k (m, NED) at the end
};

/// δ(t) of eq. 29 as a schedule of shapes for m vehicles:
///   t < at_0:                     δ_k(t) = initial_k
///   at_j <= t < at_j + dur_j:     δ_k(t) = prev_k + s(τ)·(stage_j_k − prev_k),
///                                 τ = (t − at_j)/dur_j, s = SmoothStep5
///   at_j + dur_j <= t < at_j+1:   δ_k(t) = stage_j_k
/// with prev = the offsets of stage j − 1 (initial for j = 0). δ is C² in t
/// for dur > 0 (s has zero rate and acceleration at both ends); a zero
/// duration is a jump at at_j (the new offsets hold from at_j on).
/// Every vehicle moves on the straight segment prev_k → stage_j_k with the
/// same timing, so stage offsets ordered by AssignSlots(prev, slots) keep
/// the vehicles' relative positions >= D/√2 apart throughout (CAPT, see
/// AssignSlots in control/shapes.hpp).
///
/// The queries are for the control loop: const, no allocation, no throw.
/// A vehicle index outside [0, size()) or a non-finite t gives zero offset
/// and rate (and false / −∞ / initial() for the other queries).
class FormationSchedule {
 public:
  FormationSchedule() = default;  ///< empty: no vehicles, no stages
  /// initial: δ_k per vehicle (m, NED). stages: in increasing at_s, each
  /// starting at or after the previous one ended
  /// (at_s >= prev.at_s + prev.duration_s), at_s finite, duration_s finite
  /// and >= 0, offsets of the same size as initial and finite. Throws
  /// std::invalid_argument naming the stage index, the field and the value.
  FormationSchedule(std::vector<Vector2d> initial, std::vector<FormationStage> stages);

  /// Number of vehicles m.
  int size() const { return static_cast<int>(initial_.size()); }

  /// δ_k(t) (m, NED); zero for k out of range or non-finite t.
  Vector2d Offset(int k, double t_s) const;
  /// δ̇_k(t) (m/s, NED), the exact derivative of Offset; zero outside a
  /// transition, for k out of range or non-finite t.
  Vector2d Rate(int k, double t_s) const;

  /// True while some stage is in its transition: at_s <= t < at_s + duration_s.
  bool InTransition(double t_s) const;

  /// End time (s) of the last transition that ended at or before t (a jump
  /// ends at its at_s); −∞ when none has (or t is not finite), so
  /// "t − LastChangeEnd(t) > settle" reads "settled".
  double LastChangeEnd(double t_s) const;

  /// The offsets every vehicle holds at the end of the transition in
  /// progress at t, or the current ones when none is: the offsets of the
  /// last stage with at_s <= t, initial() before the first stage (and for
  /// non-finite t). For fitting a passage ahead of time (PassageFitScale).
  const std::vector<Vector2d>& TargetAt(double t_s) const;

  const std::vector<Vector2d>& initial() const { return initial_; }
  const std::vector<FormationStage>& stages() const { return stages_; }

 private:
  /// Index of the last stage with at_s <= t, −1 when none (t finite).
  int StageAt(double t_s) const;

  std::vector<Vector2d> initial_;
  std::vector<FormationStage> stages_;
};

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

// --- The passage caps (eq. 30) ----------------------------------------------

/// Largest pairwise distance ‖δ_i − δ_j‖ of a set of offsets (m).
double MaxPairwiseDistance(std::span<const Vector2d> offsets);

/// Eq. 30 for a whole formation: every desired distance δ_ij must stay below
/// h − Δ inside a narrow area. shoal caps by one uniform scale, so the shape
/// is kept and the largest pair equals h − Δ:
///   scale = min(1, (h − Δ) / max_ij ‖δ_i − δ_j‖)
/// Returns 1 when the formation already fits, and for degenerate input.
double PassageScale(std::span<const Vector2d> offsets, double width_h, double delta);

/// Lateral extent of offsets (m) across an axis of direction axis_psi (rad,
/// NED): max − min over k of δ_k · n_⊥, with the axis' starboard normal
/// n_⊥ = (−sin ψ, cos ψ). 0 for fewer than two offsets; NaN when an offset
/// or axis_psi is not finite.
double LateralExtent(std::span<const Vector2d> offsets, double axis_psi);

/// Smallest scale PassageFitScale returns (the floor of eq. 30's cap).
inline constexpr double kMinPassageScale = 1e-3;

/// Eq. 30 generalised to any shape: scale the offsets uniformly so the
/// formation's lateral extent across a passage of width h (m) along
/// axis_psi (rad, NED) leaves a margin Δ (m):
///   scale = clamp((h − Δ) / LateralExtent(offsets, axis_psi), 1e-3, 1).
/// Returns 1 when the extent is ~0 (<= 1e-9 m, e.g. a column along the
/// axis) and for non-finite h, Δ, axis or offsets (nothing to cap);
/// returns the floor 1e-3 when h − Δ <= 0.
double PassageFitScale(std::span<const Vector2d> offsets, double axis_psi, double width_h,
                       double delta);

}  // namespace shoal
