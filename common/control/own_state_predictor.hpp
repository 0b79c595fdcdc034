// SPDX-License-Identifier: Apache-2.0
#pragma once
// Own-state delay compensation: predicts the drone's own heading and body
// velocity from the time its sensors took them to the control instant, with
// the on-board model and the commands already sent — a Smith-predictor-like
// step beyond the paper.
//
// Why: the paper's gains leave the follower yaw loop (inertia 0.12 kg·m²,
// in-degree 2) only 10–20 ms of delay margin on the vehicle's own heading
// and velocity (10 ms flies, 20 ms does not); past it the yaw moment bangs
// between the thrust limits. The
// camera's delay is already compensated (neighbours are predicted at
// constant velocity); this does the same for the own state, whose delay the
// controller sees in the sample's stamp (Measurement::own_stamp_s).
//
// Model, per body axis k (surge, sway, yaw), the 3-DOF equation of motion
// without Coriolis terms (Assumption 1, eq. 9), with the thrusters' limits:
//   m_k ν̇_k = sat(τ_k) − d_k(ν) ν_k,   d_k(ν) = dL_k + dQ_k·|ν_k|
//   ψ̇ = r
// The commands are held over each control period (zero-order hold, as the
// plant and the thrusters apply them). Over each held interval the damping
// is frozen at the interval's start, so each axis has the closed form
//   ν(h) = ν_ss + (ν0 − ν_ss)·e^{−a h},  a = d/m,  ν_ss = τ/d
//   ∫₀ʰ r = r_ss·h + (r0 − r_ss)(1 − e^{−a h})/a
// (exact for the 3-DOF model's linear damping; d → 0 gives ν0 + τh/m). The
// unmodelled dynamics, the disturbance and the current are not known on
// board and are left out: over a 50 ms horizon they move ν by well under
// 1 mm/s.

#include <array>

#include "model/types.hpp"

namespace shoal {

/// What the drone knows of its own dynamics (surge, sway, yaw).
struct OwnModel {
  Vector3d mass_diag{12.81, 20.01, 0.12};         ///< M incl. added mass (kg, kg, kg·m²)
  Vector3d damping_linear{28.27, 134.74, 0.07};   ///< dL (N·s/m, N·s/m, N·m·s)
  Vector3d damping_quadratic = Vector3d::Zero();  ///< dQ (N·s²/m², N·s²/m², N·m·s²)
  Vector3d tau_max{40.0, 20.0, 4.0};              ///< |τ_k| the thrusters deliver (N, N, N·m)

  void Validate() const;  ///< throws std::invalid_argument naming the field and value
};

class OwnStatePredictor {
 public:
  /// Commands remembered: 256 control periods (2.56 s at 100 Hz), far past
  /// the stale check's default (3 periods) and the sweep's limit on
  /// own-state delays (2 s); over a longer delay the oldest kept command
  /// stands in for the dropped ones.
  static constexpr int kHistory = 256;

  explicit OwnStatePredictor(const OwnModel& model);  ///< validates model

  /// The command sent at t_s, held from then until the next one.
  /// Non-finite entries count as zero thrust (the plant applies none on
  /// that axis). A time at or before the newest command's replaces it; one
  /// before the command ahead of that is ignored (the order is kept).
  void Record(double t_s, const Vector3d& tau) noexcept;
  /// The last recorded command was not sent after all (zero thrust went out:
  /// disarmed, stale, rejected).
  void Withhold() noexcept;
  void Reset() noexcept;

  /// Heading and body velocity at t1 from the sample (psi0, nu0) taken at t0,
  /// under the commands recorded; before the first one, zero thrust (before
  /// the oldest kept, once older ones were dropped: the oldest kept).
  /// t1 ≤ t0 or non-finite input returns the sample unchanged (false).
  bool Predict(double t0, double psi0, const Vector3d& nu0, double t1, double& psi,
               Vector3d& nu) const noexcept;

 private:
  struct Command {
    double t = 0.0;
    Vector3d tau = Vector3d::Zero();
  };
  OwnModel model_;
  std::array<Command, kHistory> hist_{};
  int head_ = 0;          // next slot to write
  int count_ = 0;         // commands held (≤ kHistory), in time order ending at head_ − 1
  bool wrapped_ = false;  // older commands were dropped
};

}  // namespace shoal
