// SPDX-License-Identifier: Apache-2.0
#include "control/neural_network.hpp"

#include <cmath>

namespace shoal {

Basis::Basis(const BasisParams& p) : p_(p) {}

void Basis::Evaluate(const Vector6d& x, NeuronVector& phi) const {
  const int s = p_.neurons;
  phi.resize(s);
  const Vector6d z = x.cwiseQuotient(p_.input_scale);
  const double span = s > 1 ? 2.0 / (s - 1) : 0.0;
  if (p_.kind == BasisKind::kGaussian) {
    const double inv2b2 = 1.0 / (2.0 * p_.width * p_.width);
    for (int k = 0; k < s; ++k) {
      const double c = s > 1 ? -1.0 + span * k : 0.0;
      phi[k] = std::exp(-(z.array() - c).square().sum() * inv2b2);
    }
  } else {
    for (int k = 0; k < s; ++k) {
      const double o = s > 1 ? -1.0 + span * k : 0.0;
      phi[k] = 1.0 / (1.0 + std::exp(-p_.kappa * (z[k % 6] - o)));
    }
  }
}

NeuralNetworkTerm::NeuralNetworkTerm(const BasisParams& basis, double gamma_w,
                                     const Vector3d& bound_per_axis, double epsilon)
    : basis_(basis),
      gamma_w_(gamma_w),
      bounds_{ProjectionBound{bound_per_axis[0], epsilon},
              ProjectionBound{bound_per_axis[1], epsilon},
              ProjectionBound{bound_per_axis[2], epsilon}} {
  w_.setZero(basis.neurons, 3);
  phi_.setZero(basis.neurons);
  y_.setZero(basis.neurons, 3);
  proj_.setZero(basis.neurons, 3);
}

Vector3d NeuralNetworkTerm::Output(const Vector6d& x) const {
  basis_.Evaluate(x, phi_);
  return w_.transpose() * phi_;
}

void NeuralNetworkTerm::Update(const Vector6d& x, const Vector3d& btpe, double dt) {
  basis_.Evaluate(x, phi_);
  y_.noalias() = phi_ * btpe.transpose();  // phi(x) · eᵀPB, s×3
  for (int j = 0; j < 3; ++j) {
    proj_.col(j) = Project(NeuronVector(w_.col(j)), NeuronVector(y_.col(j)), bounds_[j]);
  }
  w_ += (gamma_w_ * dt) * proj_;
  for (int j = 0; j < 3; ++j) {
    const double r = bounds_[j].OuterRadius(), n = w_.col(j).norm();
    if (n > r) w_.col(j) *= r / n;
  }
}

}  // namespace shoal
