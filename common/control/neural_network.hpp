// SPDX-License-Identifier: Apache-2.0
#pragma once
// Neural-network term of the DANNC law (paper eq. 1, 17–21).

#include <Eigen/Core>
#include <array>

#include "control/params.hpp"
#include "control/projection.hpp"
#include "model/types.hpp"

namespace shoal {

/// Neuron activations phi(x) ∈ R^s with fixed capacity (no heap).
using NeuronVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxNeurons, 1>;
/// Weight estimate Ŵ ∈ R^{s×3} with fixed capacity.
using WeightMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxNeurons, 3>;

/// The basis phi: R^6 -> R^s (see BasisParams for the two forms).
class Basis {
 public:
  explicit Basis(const BasisParams& p);
  int size() const { return p_.neurons; }
  /// phi(x); x = (e_x, e_y, e_psi, u, v, r), normalised by input_scale inside.
  /// 0 < phi_k ≤ 1 for both kinds.
  void Evaluate(const Vector6d& x, NeuronVector& phi) const;

 private:
  BasisParams p_;
};

/// u_NN = Ŵᵀ phi(x) (eq. 17) with the projected update (eq. 18):
///   Ŵ_dot = Γ_W · Pr(Ŵ, phi(x) · eᵀ P B)
/// integrated by explicit Euler at the control period, each column of Ŵ
/// bounded by its own θ_M√(1+ε) (eq. 21 plus a discrete-time clamp).
///
/// Network input (a reading of the paper): its x_i = (η_ib, ν_i) contains the
/// absolute pose, which a follower does not have. shoal feeds the network the
/// pose part of the consensus error e_i (relative, local) and the own body
/// velocity ν_i (what the unmodelled f_i(ν) depends on): six inputs, m = 6.
class NeuralNetworkTerm {
 public:
  /// bound_per_axis: θ_M of each column; epsilon: ε_θ shared.
  NeuralNetworkTerm(const BasisParams& basis, double gamma_w, const Vector3d& bound_per_axis,
                    double epsilon);

  /// u_NN for the current weights (N, N, N·m, body frame).
  Vector3d Output(const Vector6d& x) const;
  /// One Euler step of eq. 18 over dt with y = phi(x)·(BᵀPe)ᵀ.
  void Update(const Vector6d& x, const Vector3d& btpe, double dt);

  const WeightMatrix& weights() const { return w_; }
  void set_weights(const WeightMatrix& w) { w_ = w; }
  double WeightNorm() const { return w_.norm(); }  ///< Frobenius norm ‖Ŵ‖
  const ProjectionBound& bound(int axis) const { return bounds_[axis]; }
  void Reset() { w_.setZero(); }

 private:
  Basis basis_;
  double gamma_w_;
  std::array<ProjectionBound, 3> bounds_;
  WeightMatrix w_;
  mutable NeuronVector phi_;
  WeightMatrix y_, proj_;
};

}  // namespace shoal
