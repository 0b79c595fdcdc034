// SPDX-License-Identifier: Apache-2.0
#include "control/params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shoal {
namespace {

template <typename T>
void Require(bool ok, const char* field, const T& value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << "'" << field << "' = " << value << ": " << what;
  throw std::invalid_argument(msg.str());
}

bool Pos(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNeg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

void ControllerParams::Validate() const {
  Require(q_diag.allFinite() && (q_diag.array() > 0).all(), "controller.q_diag", q_diag.transpose(),
          "must be finite and positive (Q positive definite)");
  Require(basis.neurons >= 1 && basis.neurons <= kMaxNeurons, "controller.neurons", basis.neurons,
          "must be in [1, 64]");
  Require(Pos(basis.width), "controller.width", basis.width, "must be finite and positive");
  Require(Pos(basis.kappa), "controller.kappa", basis.kappa, "must be finite and positive");
  Require(basis.input_scale.allFinite() && (basis.input_scale.array() > 0).all(),
          "controller.input_scale", basis.input_scale.transpose(), "must be finite and positive");
  Require(heave_q.allFinite() && (heave_q.array() > 0).all(), "controller.heave_q",
          heave_q.transpose(), "must be finite and positive");
  Require(NonNeg(gamma_c), "controller.gamma_c", gamma_c, "must be finite and >= 0");
  Require(Pos(c_min), "controller.c_min", c_min, "must be finite and positive");
  Require(std::isfinite(c_max) && c_max >= c_min, "controller.c_max", c_max, "must be >= c_min");
  Require(std::isfinite(c0) && c0 >= c_min && c0 <= c_max, "controller.c0", c0,
          "must lie in [c_min, c_max]");
  Require(NonNeg(gamma_w), "controller.gamma_w", gamma_w, "must be finite and >= 0");
  Require(w_bound.allFinite() && (w_bound.array() > 0).all(), "controller.w_bound",
          w_bound.transpose(), "must be finite and positive");
  Require(Pos(w_epsilon) && w_epsilon <= 1.0, "controller.w_epsilon", w_epsilon,
          "must be in (0, 1]");
  Require(NonNeg(gamma_s), "controller.gamma_s", gamma_s, "must be finite and >= 0");
  Require(NonNeg(s_max), "controller.s_max", s_max, "must be finite and >= 0");
  Require(Pos(robust_floor), "controller.robust_floor", robust_floor,
          "must be finite and positive");
}

void CollisionAvoidanceParams::Validate() const {
  Require(Pos(d_in), "collision_avoidance.d_in", d_in, "must be finite and positive");
  Require(std::isfinite(d_out) && d_out > d_in, "collision_avoidance.d_out", d_out,
          "must be greater than d_in");
  Require(Pos(sigma), "collision_avoidance.sigma", sigma, "must be finite and positive");
  Require(NonNeg(gain), "collision_avoidance.gain", gain, "must be finite and >= 0");
}

void ObstacleAvoidanceParams::Validate() const {
  Require(Pos(r_in), "obstacle_avoidance.r_in", r_in, "must be finite and positive");
  Require(NonNeg(clearance), "obstacle_avoidance.clearance", clearance, "must be finite and >= 0");
  Require(Pos(ramp_length), "obstacle_avoidance.ramp_length", ramp_length,
          "must be finite and positive");
  Require(Pos(max_shift) && max_shift <= 30.0, "obstacle_avoidance.max_shift", max_shift,
          "must be in (0, 30]");
}

void ObstacleRepulsionParams::Validate() const {
  Require(NonNeg(clearance), "obstacle_repulsion.clearance", clearance, "must be finite and >= 0");
  Require(Pos(band), "obstacle_repulsion.band", band, "must be finite and positive");
  Require(NonNeg(gain), "obstacle_repulsion.gain", gain, "must be finite and >= 0");
  Require(NonNeg(damping), "obstacle_repulsion.damping", damping, "must be finite and >= 0");
}

void FormationParams::Validate() const {
  Require(Pos(scale_rate), "formation.scale_rate", scale_rate, "must be finite and positive");
  Require(NonNeg(passage_lookahead), "formation.passage_lookahead", passage_lookahead,
          "must be finite and >= 0");
  Require(NonNeg(passage_exit_margin), "formation.passage_exit_margin", passage_exit_margin,
          "must be finite and >= 0");
  Require(NonNeg(passage_memory_s), "formation.passage_memory_s", passage_memory_s,
          "must be finite and >= 0");
}

}  // namespace shoal
