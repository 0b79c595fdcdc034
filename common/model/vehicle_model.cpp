// SPDX-License-Identifier: Apache-2.0
#include "model/vehicle_model.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "model/rk4.hpp"

namespace shoal {
namespace {

void Require(bool ok, const std::string& field, const Vector3d& value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << "vehicle parameter '" << field << "' = [" << value.transpose() << "] " << what;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void VehicleParams::Validate() const {
  Require(mass_diag.allFinite() && (mass_diag.array() > 0).all(), "mass_diag", mass_diag,
          "must be finite and positive");
  Require(damping_diag.allFinite() && (damping_diag.array() >= 0).all(), "damping_diag",
          damping_diag, "must be finite and non-negative");
  Require(tau_max.allFinite() && (tau_max.array() > 0).all(), "tau_max", tau_max,
          "must be finite and positive");
  Require(current_ned.allFinite(), "current_ned", Vector3d(current_ned.x(), current_ned.y(), 0),
          "must be finite");
}

VehicleModel::VehicleModel(const VehicleParams& params) : params_(params) {
  params_.Validate();
  inv_mass_ = params_.mass_diag.cwiseInverse();
}

Vector3d VehicleModel::Saturate(const Vector3d& tau_cmd) const {
  Vector3d out;
  for (int k = 0; k < 3; ++k) {
    const double v = tau_cmd[k];
    out[k] = std::isfinite(v) ? std::clamp(v, -params_.tau_max[k], params_.tau_max[k]) : 0.0;
  }
  return out;
}

Vector3d VehicleModel::Unmodelled(const Vector3d& nu) {
  const double u = nu[0], v = nu[1], r = nu[2];
  return {-0.01 * u * v * v, -0.02 * u * v, -0.01 * r * u};
}

Vector3d VehicleModel::Disturbance(double t) {
  return {-0.1 * std::sin(0.5 * t) * std::cos(0.3 * t),
          -0.1 * std::sin(0.2 * t) * std::cos(0.5 * t),
          -0.1 * std::sin(0.1 * t) * std::cos(0.6 * t)};
}

Vector6d VehicleModel::Derivative(double t, const Vector6d& x, const Vector3d& tau) const {
  const double psi = x[2];
  const Vector3d nu = x.tail<3>();
  // Current in the body frame; irrotational, so it has no yaw component.
  const Vector2d vc_b = Rot2(psi).transpose() * params_.current_ned;
  const Vector3d nu_r(nu[0] - vc_b[0], nu[1] - vc_b[1], nu[2]);

  Vector3d force = tau - params_.damping_diag.cwiseProduct(nu_r);
  if (params_.unmodelled_dynamics) force += Unmodelled(nu_r);
  if (params_.disturbance) force += Disturbance(t);

  Vector6d dx;
  dx.head<3>() = Rot3(psi) * nu;                 // eq. 2
  dx.tail<3>() = inv_mass_.cwiseProduct(force);  // eq. 3 / 9
  return dx;
}

VehicleState VehicleModel::Step(double t, const VehicleState& s, const Vector3d& tau,
                                double h) const {
  Vector6d x;
  x << s.eta, s.nu;
  const auto f = [this, &tau](double ti, const Vector6d& xi) { return Derivative(ti, xi, tau); };
  const Vector6d xn = Rk4Step(f, t, x, h);
  VehicleState out;
  out.eta = xn.head<3>();
  out.eta[2] = WrapAngle(out.eta[2]);
  out.nu = xn.tail<3>();
  return out;
}

}  // namespace shoal
