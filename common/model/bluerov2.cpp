// SPDX-License-Identifier: Apache-2.0
#include "model/bluerov2.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "model/rk4.hpp"

namespace shoal {
namespace {

/// Skew-symmetric cross-product matrix, S(a)·b = a × b ([Fossen 2021] §2.1).
Matrix3d Smtrx(const Vector3d& a) {
  Matrix3d s;
  s << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return s;
}

/// R_nb(Θ) = R_z(psi)·R_y(theta)·R_x(phi), body to NED ([Fossen 2021] §2.2.1).
Matrix3d Rzyx(double phi, double theta, double psi) {
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), sth = std::sin(theta);
  const double cpsi = std::cos(psi), spsi = std::sin(psi);
  Matrix3d r;
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

/// Euler-angle rate matrix T(Θ): Θ_dot = T(Θ)·omega ([Fossen 2021] §2.2.1).
Matrix3d Tzyx(double phi, double theta) {
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), tth = std::tan(theta);
  Matrix3d t;
  t << 1.0, sphi * tth, cphi * tth,  //
      0.0, cphi, -sphi,              //
      0.0, sphi / cth, cphi / cth;
  return t;
}

template <typename Value>
void Require(bool ok, const std::string& field, const Value& value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << "bluerov2 parameter '" << field << "' = ";
  if constexpr (std::is_arithmetic_v<Value>) {
    msg << value;
  } else {
    const Eigen::IOFormat one_line(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", " ");
    msg << "[" << value.transpose().format(one_line) << "]";
  }
  msg << " " << what;
  throw std::invalid_argument(msg.str());
}

void RequirePositive(double v, const char* field) {
  Require(std::isfinite(v) && v > 0.0, field, v, "must be finite and positive");
}

template <typename Vec>
void RequireNonNegative(const Vec& v, const char* field) {
  Require(v.allFinite() && (v.array() >= 0.0).all(), field, v, "must be finite and non-negative");
}

template <typename Vec>
void RequireAllPositive(const Vec& v, const char* field) {
  Require(v.allFinite() && (v.array() > 0.0).all(), field, v, "must be finite and positive");
}

template <typename Vec>
void RequireFinite(const Vec& v, const char* field) {
  Require(v.allFinite(), field, v, "must be finite");
}

/// Copy of tau with non-finite entries set to 0.
Vector6d Sanitized(const Vector6d& tau) {
  Vector6d out;
  for (int k = 0; k < 6; ++k) out[k] = std::isfinite(tau[k]) ? tau[k] : 0.0;
  return out;
}

}  // namespace

Matrix38d Bluerov2HeavyThrusterPositions() {
  Matrix38d r;
  // clang-format off
  r << 0.156,  0.156, -0.156, -0.156,  0.120,  0.120, -0.120, -0.120,
       0.111, -0.111,  0.111, -0.111,  0.218, -0.218,  0.218, -0.218,
       0.085,  0.085,  0.085,  0.085,  0.0,    0.0,    0.0,    0.0;
  // clang-format on
  return r;
}

Matrix38d Bluerov2HeavyThrusterDirections() {
  const double c = std::numbers::sqrt2 / 2.0;
  Matrix38d d;
  // clang-format off
  d <<  c,  c, -c, -c,  0.0,  0.0,  0.0,  0.0,
       -c,  c, -c,  c,  0.0,  0.0,  0.0,  0.0,
       0.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0, -1.0;
  // clang-format on
  return d;
}

void Bluerov2Params::Validate() const {
  RequirePositive(mass, "mass");
  RequirePositive(weight, "weight");
  Require(std::isfinite(buoyancy) && buoyancy >= 0.0, "buoyancy", buoyancy,
          "must be finite and non-negative");
  RequireFinite(r_g_b, "r_g_b");
  RequireFinite(r_b_b, "r_b_b");
  RequireAllPositive(inertia_diag, "inertia_diag");
  RequireNonNegative(added_mass, "added_mass");
  RequireNonNegative(linear_damping, "linear_damping");
  RequireNonNegative(quadratic_damping, "quadratic_damping");
  for (int k = 0; k < 8; ++k) {
    const std::string col = " column " + std::to_string(k);
    const Vector3d r = thruster_positions_b.col(k);
    Require(r.allFinite(), "thruster_positions_b" + col, r, "must be finite");
    const Vector3d d = thruster_directions_b.col(k);
    Require(d.allFinite() && d.norm() > 1e-9, "thruster_directions_b" + col, d,
            "must be finite and non-zero");
  }
  RequireAllPositive(thrust_fwd_max, "thrust_fwd_max");
  RequireAllPositive(thrust_rev_max, "thrust_rev_max");
  RequireFinite(current_ned, "current_ned");
}

Matrix6d JacobianEta(const Vector6d& eta) {
  Matrix6d j = Matrix6d::Zero();
  j.topLeftCorner<3, 3>() = Rzyx(eta[3], eta[4], eta[5]);
  j.bottomRightCorner<3, 3>() = Tzyx(eta[3], eta[4]);
  return j;
}

Bluerov2Model::Bluerov2Model(const Bluerov2Params& params) : params_(params) {
  params_.Validate();
  const double m = params_.mass;
  const Matrix3d s_rg = Smtrx(params_.r_g_b);
  inertia_b_ = Matrix3d(params_.inertia_diag.asDiagonal()) - m * s_rg * s_rg;
  mass_.topLeftCorner<3, 3>() = m * Matrix3d::Identity();
  mass_.topRightCorner<3, 3>() = -m * s_rg;
  mass_.bottomLeftCorner<3, 3>() = m * s_rg;
  mass_.bottomRightCorner<3, 3>() = inertia_b_;
  mass_ += Matrix6d(params_.added_mass.asDiagonal());
  mass_inv_ = mass_.llt().solve(Matrix6d::Identity());
}

Matrix6d Bluerov2Model::CoriolisRigidBody(const Vector6d& nu) const {
  const double m = params_.mass;
  const Matrix3d s_w = Smtrx(nu.tail<3>());
  const Matrix3d s_rg = Smtrx(params_.r_g_b);
  Matrix6d c;
  c.topLeftCorner<3, 3>() = m * s_w;
  c.topRightCorner<3, 3>() = -m * s_w * s_rg;
  c.bottomLeftCorner<3, 3>() = m * s_rg * s_w;
  c.bottomRightCorner<3, 3>() = -Smtrx(inertia_b_ * nu.tail<3>());
  return c;
}

Matrix6d Bluerov2Model::CoriolisAddedMass(const Vector6d& nu_r) const {
  // M_A is diagonal: A11·nu1 + A12·nu2 = a_lin ∘ nu1, A21·nu1 + A22·nu2 = a_ang ∘ nu2.
  const Vector3d a1 = params_.added_mass.head<3>().cwiseProduct(nu_r.head<3>());
  const Vector3d a2 = params_.added_mass.tail<3>().cwiseProduct(nu_r.tail<3>());
  const Matrix3d s_a1 = Smtrx(a1);
  Matrix6d c;
  c.topLeftCorner<3, 3>().setZero();
  c.topRightCorner<3, 3>() = -s_a1;
  c.bottomLeftCorner<3, 3>() = -s_a1;
  c.bottomRightCorner<3, 3>() = -Smtrx(a2);
  return c;
}

Matrix6d Bluerov2Model::Coriolis(const Vector6d& nu_r) const {
  return CoriolisRigidBody(nu_r) + CoriolisAddedMass(nu_r);
}

Matrix6d Bluerov2Model::Damping(const Vector6d& nu_r) const {
  const Vector6d d =
      params_.linear_damping + params_.quadratic_damping.cwiseProduct(nu_r.cwiseAbs());
  return d.asDiagonal();
}

Vector6d Bluerov2Model::Restoring(const Vector6d& eta) const {
  const double w = params_.weight, b = params_.buoyancy;
  const Vector3d& rg = params_.r_g_b;
  const Vector3d& rb = params_.r_b_b;
  const double sphi = std::sin(eta[3]), cphi = std::cos(eta[3]);
  const double sth = std::sin(eta[4]), cth = std::cos(eta[4]);
  // Moment arms weighted by the forces: (x_g W − x_b B, y_g W − y_b B, z_g W − z_b B).
  const Vector3d wb = w * rg - b * rb;
  Vector6d g;
  g << (w - b) * sth,                              //
      -(w - b) * cth * sphi,                       //
      -(w - b) * cth * cphi,                       //
      -wb.y() * cth * cphi + wb.z() * cth * sphi,  //
      wb.z() * sth + wb.x() * cth * cphi,          //
      -wb.x() * cth * sphi - wb.y() * sth;
  return g;
}

double Bluerov2Model::PotentialEnergy(const Vector6d& eta) const {
  const Matrix3d r = Rzyx(eta[3], eta[4], eta[5]);
  const double z_g_n = eta[2] + r.row(2).dot(params_.r_g_b);
  const double z_b_n = eta[2] + r.row(2).dot(params_.r_b_b);
  return -params_.weight * z_g_n + params_.buoyancy * z_b_n;
}

double Bluerov2Model::KineticEnergy(const Vector6d& nu) const { return 0.5 * nu.dot(mass_ * nu); }

Vector12d Bluerov2Model::Derivative(const Vector12d& x, const Vector6d& tau) const {
  const Vector6d eta = x.head<6>();
  const Vector6d nu = x.tail<6>();
  const Matrix3d r_nb = Rzyx(eta[3], eta[4], eta[5]);
  const Vector3d omega = nu.tail<3>();

  // Current in the body frame; irrotational, so nu_c has no angular part.
  const Vector3d v_c_b = r_nb.transpose() * params_.current_ned;
  Vector6d nu_r = nu;
  nu_r.head<3>() -= v_c_b;

  const Vector6d rhs = tau - Coriolis(nu_r) * nu_r - Damping(nu_r) * nu_r - Restoring(eta);
  Vector6d nu_dot = mass_inv_ * rhs;       // nu_r_dot
  nu_dot.head<3>() -= omega.cross(v_c_b);  // + nu_c_dot = −S(omega)·v_c_b

  Vector12d dx;
  dx.head<3>() = r_nb * nu.head<3>();               // eq. 2.40, linear
  dx.segment<3>(3) = Tzyx(eta[3], eta[4]) * omega;  // eq. 2.40, angular
  dx.tail<6>() = nu_dot;
  return dx;
}

Vehicle6State Bluerov2Model::Step(const Vehicle6State& s, const Vector6d& tau, double h) const {
  const Vector6d tau_ok = Sanitized(tau);
  Vector12d x;
  x << s.eta, s.nu;
  const auto f = [this, &tau_ok](double /*t*/, const Vector12d& xi) {
    return Derivative(xi, tau_ok);
  };
  const Vector12d xn = Rk4Step(f, 0.0, x, h);
  Vehicle6State out;
  out.eta = xn.head<6>();
  out.eta[3] = WrapAngle(out.eta[3]);
  out.eta[5] = WrapAngle(out.eta[5]);
  out.nu = xn.tail<6>();
  return out;
}

ThrusterAllocation::ThrusterAllocation(const Bluerov2Params& params) {
  params.Validate();
  fwd_max_ = params.thrust_fwd_max;
  rev_max_ = params.thrust_rev_max;
  for (int k = 0; k < 8; ++k) {
    const Vector3d d = params.thruster_directions_b.col(k).normalized();
    const Vector3d r = params.thruster_positions_b.col(k);
    config_.col(k) << d, r.cross(d);
  }
  const Eigen::CompleteOrthogonalDecomposition<Matrix68d> cod(config_);
  if (cod.rank() < 6) {
    std::ostringstream msg;
    msg << "bluerov2 thruster layout (thruster_positions_b, thruster_directions_b) has rank "
        << cod.rank() << " < 6: configuration matrix T =\n"
        << config_;
    throw std::invalid_argument(msg.str());
  }
  pinv_ = cod.pseudoInverse();
  for (int k = 0; k < 6; ++k) {
    const Vector8d f = pinv_.col(k);
    const double ratio = std::max(MaxRatio(f), MaxRatio(Vector8d(-f)));
    capacity_[k] = 1.0 / ratio;  // ratio > 0: T⁺ has full column rank
  }
}

double ThrusterAllocation::MaxRatio(const Vector8d& f) const {
  double ratio = 0.0;
  for (int k = 0; k < 8; ++k) {
    ratio = std::max(ratio, f[k] >= 0.0 ? f[k] / fwd_max_[k] : -f[k] / rev_max_[k]);
  }
  return ratio;
}

Vector8d ThrusterAllocation::Allocate(const Vector6d& tau_wanted) const {
  Vector8d f = pinv_ * Sanitized(tau_wanted);
  const double ratio = MaxRatio(f);
  if (ratio > 1.0) f /= ratio;
  for (int k = 0; k < 8; ++k) f[k] = std::clamp(f[k], -rev_max_[k], fwd_max_[k]);
  return f;
}

}  // namespace shoal
