// SPDX-License-Identifier: Apache-2.0
// Tests of the 6-DOF BlueROV2 Heavy model and its thrust allocation
// (common/model/bluerov2.hpp): the parameter set of von Benzon et al. 2022,
// validation, the structure of M, C, D (symmetric positive definite, skew-
// symmetric, positive), g(eta) = J(eta)ᵀ·∇U, the energy balance, passive roll
// and pitch stability, terminal speeds against the damping law, the current,
// and the allocation (rank, exact reproduction, uniform scaling, non-finite input).

#include "model/bluerov2.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace shoal {
namespace {

using Catch::Matchers::Contains;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrtHalf = std::numbers::sqrt2 / 2.0;

/// Default vehicle with its CG and CB moved off the axes, so that every
/// coupling term of M_RB, C_RB and g(eta) is exercised.
Bluerov2Params OffsetParams() {
  Bluerov2Params p;
  p.r_g_b = Vector3d(0.01, -0.02, 0.03);
  p.r_b_b = Vector3d(-0.005, 0.01, -0.02);
  return p;
}

/// The default vehicle trimmed neutrally buoyant (B = W): its potential energy
/// then has a floor, U_min = W·(z_b − z_g) = −0.01·W at level attitude.
Bluerov2Params NeutralParams() {
  Bluerov2Params p;
  p.buoyancy = p.weight;
  return p;
}

Vector6d RandomVector6(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Vector6d v;
  for (int k = 0; k < 6; ++k) v[k] = dist(rng);
  return v;
}

Vector6d RandomEta(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-5.0, 5.0), tilt(-1.2, 1.2), yaw(-3.0, 3.0);
  Vector6d eta;
  eta << pos(rng), pos(rng), pos(rng), tilt(rng), tilt(rng), yaw(rng);
  return eta;
}

/// Central-difference gradient of U(eta).
Vector6d GradientU(const Bluerov2Model& model, const Vector6d& eta) {
  constexpr double kH = 1e-6;
  Vector6d grad;
  for (int k = 0; k < 6; ++k) {
    Vector6d plus = eta, minus = eta;
    plus[k] += kH;
    minus[k] -= kH;
    grad[k] = (model.PotentialEnergy(plus) - model.PotentialEnergy(minus)) / (2.0 * kH);
  }
  return grad;
}

double Energy(const Bluerov2Model& model, const Vehicle6State& s) {
  return model.KineticEnergy(s.nu) + model.PotentialEnergy(s.eta);
}

/// Largest thrust-to-limit ratio of f (f_k / fwd_max or −f_k / rev_max).
double MaxRatio(const Bluerov2Params& p, const Vector8d& f) {
  double ratio = 0.0;
  for (int k = 0; k < 8; ++k) {
    ratio = std::max(ratio, f[k] >= 0.0 ? f[k] / p.thrust_fwd_max[k] : -f[k] / p.thrust_rev_max[k]);
  }
  return ratio;
}

/// Positive root of (a_lin + a_quad·|x|)·x = force for force > 0.
double TerminalSpeed(double a_lin, double a_quad, double force) {
  return (-a_lin + std::sqrt(a_lin * a_lin + 4.0 * a_quad * force)) / (2.0 * a_quad);
}

TEST_CASE("Default parameters are von Benzon et al. 2022, Table A1 (Heavy)", "[bluerov2]") {
  const Bluerov2Params p;
  CHECK(p.mass == 13.5);
  CHECK(p.weight == Approx(132.57));              // 13.5 kg · 9.82 m/s²
  CHECK(p.buoyancy == Approx(131.588));           // 1000 kg/m³ · 9.82 · 0.0134 m³
  CHECK(p.weight - p.buoyancy == Approx(0.982));  // 0.98 N heavy in fresh water
  CHECK(p.r_g_b == Vector3d::Zero());
  CHECK(p.r_b_b == Vector3d(0.0, 0.0, -0.01));  // CB 1 cm above the CG (z down)
  CHECK(p.inertia_diag == Vector3d(0.26, 0.23, 0.37));
  CHECK(p.added_mass == Vector6d(6.36, 7.12, 18.68, 0.189, 0.135, 0.222));
  CHECK(p.linear_damping == Vector6d(13.7, 0.0, 33.0, 0.0, 0.8, 0.0));
  CHECK(p.quadratic_damping == Vector6d(141.0, 217.0, 190.0, 1.19, 0.47, 1.5));
  CHECK((p.thrust_fwd_max.array() == 51.5).all());  // T200 at 16 V
  CHECK((p.thrust_rev_max.array() == 40.2).all());
  CHECK(p.current_ned == Vector3d::Zero());
  CHECK_NOTHROW(p.Validate());

  // The stored layout is the paper's rotation recipe r_k = R_z(alpha_k)·r_0,
  // d_k = R_z(beta_k)·d_0 evaluated (to < 1.5 mm: the paper rounds alpha to
  // two decimals).
  const auto rz = [](double a) {
    return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
  };
  const Vector3d r_h(0.156, 0.111, 0.085), r_v(0.120, 0.218, 0.0), d_h(kSqrtHalf, -kSqrtHalf, 0.0);
  const double alpha_h[4] = {0.0, 5.05, 1.91, std::numbers::pi};
  const double alpha_v[4] = {0.0, 4.15, 1.01, std::numbers::pi};
  const double beta[4] = {0.0, std::numbers::pi / 2, 3 * std::numbers::pi / 2, std::numbers::pi};
  for (int k = 0; k < 4; ++k) {
    INFO("thruster " << k + 1 << " and " << k + 5);
    CHECK((p.thruster_positions_b.col(k) - rz(alpha_h[k]) * r_h).norm() < 1.5e-3);
    CHECK((p.thruster_positions_b.col(k + 4) - rz(alpha_v[k]) * r_v).norm() < 1.5e-3);
    CHECK((p.thruster_directions_b.col(k) - rz(beta[k]) * d_h).norm() < 1e-15);
    CHECK(p.thruster_directions_b.col(k + 4) == Vector3d(0.0, 0.0, -1.0));
  }
}

TEST_CASE("Bluerov2Params::Validate names the bad field and value", "[bluerov2][validate]") {
  const auto error_of = [](const Bluerov2Params& p) -> std::string {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Bluerov2Params p;
  SECTION("non-positive mass") {
    p.mass = 0.0;
    CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
    CHECK_THAT(error_of(p), Contains("'mass'"));
    p.mass = -2.5;
    CHECK_THAT(error_of(p), Contains("'mass'") && Contains("-2.5"));
    CHECK_THROWS_AS(Bluerov2Model(p), std::invalid_argument);
    CHECK_THROWS_AS(ThrusterAllocation(p), std::invalid_argument);
  }
  SECTION("NaN weight, negative buoyancy") {
    p.weight = kNaN;
    CHECK_THAT(error_of(p), Contains("'weight'"));
    p.weight = 130.0;
    p.buoyancy = -1.0;
    CHECK_THAT(error_of(p), Contains("'buoyancy'") && Contains("-1"));
  }
  SECTION("non-finite centre of gravity or buoyancy") {
    p.r_g_b.y() = kInf;
    CHECK_THAT(error_of(p), Contains("'r_g_b'"));
    p.r_g_b.y() = 0.0;
    p.r_b_b.z() = kNaN;
    CHECK_THAT(error_of(p), Contains("'r_b_b'"));
  }
  SECTION("non-positive inertia") {
    p.inertia_diag[2] = 0.0;
    CHECK_THAT(error_of(p), Contains("'inertia_diag'") && Contains("0.26 0.23 0"));
  }
  SECTION("negative or NaN added mass and damping") {
    p.added_mass[3] = -0.189;
    CHECK_THAT(error_of(p), Contains("'added_mass'") && Contains("-0.189"));
    p.added_mass[3] = 0.189;
    p.linear_damping[0] = -13.7;
    CHECK_THAT(error_of(p), Contains("'linear_damping'") && Contains("-13.7"));
    p.linear_damping[0] = 13.7;
    p.quadratic_damping[5] = kNaN;
    CHECK_THAT(error_of(p), Contains("'quadratic_damping'"));
  }
  SECTION("zero damping and zero added mass are allowed") {
    p.linear_damping.setZero();
    p.added_mass.setZero();
    CHECK_NOTHROW(p.Validate());
  }
  SECTION("zero-length or non-finite thruster direction, non-finite position") {
    p.thruster_directions_b.col(3).setZero();
    CHECK_THAT(error_of(p), Contains("'thruster_directions_b column 3'") && Contains("0 0 0"));
    p.thruster_directions_b.col(3) = Vector3d(kNaN, 0.0, 0.0);
    CHECK_THAT(error_of(p), Contains("'thruster_directions_b column 3'"));
    p.thruster_directions_b.col(3) = Vector3d(-1.0, 1.0, 0.0);  // any non-zero length is fine
    CHECK_NOTHROW(p.Validate());
    p.thruster_positions_b(0, 6) = kInf;
    CHECK_THAT(error_of(p), Contains("'thruster_positions_b column 6'"));
  }
  SECTION("non-positive thrust limits") {
    p.thrust_fwd_max[7] = 0.0;
    CHECK_THAT(error_of(p), Contains("'thrust_fwd_max'"));
    p.thrust_fwd_max[7] = 51.5;
    p.thrust_rev_max[0] = -40.2;
    CHECK_THAT(error_of(p), Contains("'thrust_rev_max'") && Contains("-40.2"));
  }
  SECTION("non-finite current") {
    p.current_ned[1] = kInf;
    CHECK_THAT(error_of(p), Contains("'current_ned'") && Contains("inf"));
  }
}

TEST_CASE("M = M_RB + M_A is symmetric positive definite (Fossen eq. 3.44)", "[bluerov2][mass]") {
  SECTION("paper's vehicle: diagonal, m + added mass") {
    const Bluerov2Model model{Bluerov2Params{}};
    const Matrix6d& m = model.MassMatrix();
    const Vector6d expected(13.5 + 6.36, 13.5 + 7.12, 13.5 + 18.68, 0.26 + 0.189, 0.23 + 0.135,
                            0.37 + 0.222);
    CHECK((m.diagonal() - expected).norm() < 1e-14);
    CHECK((m - Matrix6d(expected.asDiagonal())).norm() < 1e-14);
  }
  SECTION("CG off the origin: coupling m·S(r_g), parallel-axis inertia") {
    const Bluerov2Params p = OffsetParams();
    const Bluerov2Model model(p);
    const Matrix6d& m = model.MassMatrix();
    CHECK((m - m.transpose()).norm() < 1e-15);
    // Lower-left block m·S(r_g): m·S(r_g)·v = m·r_g × v.
    const Vector3d v(0.3, -0.7, 1.1);
    CHECK((m.bottomLeftCorner<3, 3>() * v - p.mass * p.r_g_b.cross(v)).norm() < 1e-14);
    // I_b(0,0) = Ix + m·(y_g² + z_g²) + K_pdot.
    CHECK(m(3, 3) == Approx(0.26 + 13.5 * (0.02 * 0.02 + 0.03 * 0.03) + 0.189));
    CHECK(m(3, 4) == Approx(-13.5 * 0.01 * -0.02));  // −m·x_g·y_g
    Eigen::SelfAdjointEigenSolver<Matrix6d> eig(m);
    CHECK(eig.eigenvalues().minCoeff() > 0.3);
    CHECK(m.llt().info() == Eigen::Success);
  }
}

TEST_CASE("Coriolis matrices are skew-symmetric and give the rigid-body force",
          "[bluerov2][coriolis]") {
  std::mt19937 rng(20221205);
  for (const Bluerov2Params& p : {Bluerov2Params{}, OffsetParams()}) {
    const Bluerov2Model model(p);
    const Matrix3d i_b = model.MassMatrix().bottomRightCorner<3, 3>() -
                         Matrix3d(p.added_mass.tail<3>().asDiagonal());
    for (int trial = 0; trial < 50; ++trial) {
      const Vector6d nu = RandomVector6(rng, -2.0, 2.0);
      const Matrix6d c = model.Coriolis(nu);
      const Matrix6d c_rb = model.CoriolisRigidBody(nu);
      const Matrix6d c_a = model.CoriolisAddedMass(nu);
      CHECK((c_rb + c_rb.transpose()).norm() < 1e-13);
      CHECK((c_a + c_a.transpose()).norm() < 1e-13);
      CHECK((c + c.transpose()).norm() < 1e-13);
      CHECK((c - c_rb - c_a).norm() < 1e-13);
      CHECK(std::abs(nu.dot(c * nu)) < 1e-12);  // C does no work
      // C_RB(nu)·nu = [m(w × v + w × (w × r_g)); m·r_g × (w × v) + w × (I_b·w)].
      const Vector3d v = nu.head<3>(), w = nu.tail<3>();
      Vector6d f;
      f << p.mass * (w.cross(v) + w.cross(w.cross(p.r_g_b))),
          p.mass * p.r_g_b.cross(w.cross(v)) + w.cross(i_b * w);
      CHECK((c_rb * nu - f).norm() < 1e-12);
    }
  }
  // Munk moment of the paper's vehicle in combined surge and heave: the pitch
  // row of C_A(nu)·nu is −(a_w − a_u)·u·w with the stored magnitudes
  // a_u = 6.36, a_w = 18.68 (kg).
  const Bluerov2Model model{Bluerov2Params{}};
  Vector6d nu = Vector6d::Zero();
  nu[0] = 0.5;
  nu[2] = 0.2;
  CHECK((model.CoriolisAddedMass(nu) * nu)[4] == Approx(-(18.68 - 6.36) * 0.5 * 0.2));
}

TEST_CASE("Damping D = D_L + D_NL|nu_r| is diagonal and positive", "[bluerov2][damping]") {
  const Bluerov2Model model{Bluerov2Params{}};
  Vector6d nu_r;
  nu_r << 0.5, -0.4, 0.3, -0.2, 0.1, -1.0;
  const Matrix6d d = model.Damping(nu_r);
  const Vector6d expected(13.7 + 141.0 * 0.5, 217.0 * 0.4, 33.0 + 190.0 * 0.3, 1.19 * 0.2,
                          0.8 + 0.47 * 0.1, 1.5 * 1.0);
  CHECK((d.diagonal() - expected).norm() < 1e-12);
  CHECK((d - Matrix6d(d.diagonal().asDiagonal())).norm() == 0.0);
  CHECK(nu_r.dot(d * nu_r) > 0.0);
  CHECK(model.Damping(Vector6d::Zero()).diagonal() == Bluerov2Params{}.linear_damping);
}

TEST_CASE("Kinematics J(eta) = blkdiag(R_nb, T) (Fossen eq. 2.40)", "[bluerov2][kinematics]") {
  CHECK((JacobianEta(Vector6d::Zero()) - Matrix6d::Identity()).norm() < 1e-15);
  Vector6d eta = Vector6d::Zero();
  eta[5] = std::numbers::pi / 2;  // heading east: body x is NED east
  const Matrix6d j = JacobianEta(eta);
  CHECK((j.topLeftCorner<3, 3>() * Vector3d::UnitX() - Vector3d::UnitY()).norm() < 1e-15);
  eta << 1.0, 2.0, 3.0, 0.3, -0.4, 2.0;
  const Matrix3d r = JacobianEta(eta).topLeftCorner<3, 3>();
  CHECK((r.transpose() * r - Matrix3d::Identity()).norm() < 1e-15);
  CHECK(r.determinant() == Approx(1.0));
  const Matrix3d expected =
      (Eigen::AngleAxisd(2.0, Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.4, Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.3, Vector3d::UnitX()))
          .toRotationMatrix();
  CHECK((r - expected).norm() < 1e-15);
  // Pure body roll rate at zero pitch is pure phi rate; at pitch theta a yaw
  // rate r gives psi_dot = r·cos(phi)/cos(theta).
  const Matrix3d t = JacobianEta(eta).bottomRightCorner<3, 3>();
  CHECK((t * Vector3d::UnitX() - Vector3d::UnitX()).norm() < 1e-15);
  CHECK((t * Vector3d::UnitZ())[2] == Approx(std::cos(0.3) / std::cos(-0.4)));
}

TEST_CASE("Restoring g(eta) = J(eta)ᵀ ∂U/∂eta (Fossen eq. 4.6)", "[bluerov2][restoring]") {
  SECTION("known answers of the paper's vehicle") {
    const Bluerov2Params p;
    const Bluerov2Model model(p);
    Vector6d eta = Vector6d::Zero();
    Vector6d g = model.Restoring(eta);
    // Level: net weight W − B = 0.982 N pushes down (+z), on the left-hand side.
    CHECK(g[2] == Approx(-(p.weight - p.buoyancy)));
    CHECK(g.head<2>().norm() == 0.0);
    CHECK(g.tail<3>().norm() == 0.0);
    // Rolled by 0.3 rad: righting moment −B·BG·sin(phi) = −131.588·0.01·sin 0.3.
    eta[3] = 0.3;
    g = model.Restoring(eta);
    CHECK(g[3] == Approx(p.buoyancy * 0.01 * std::sin(0.3)));  // LHS: tau_K = −g[3]
    // Pitched by −0.2 rad: g[4] = −z_b·B·sin(theta) = 0.01·B·sin(−0.2).
    eta << 0.0, 0.0, 0.0, 0.0, -0.2, 1.0;
    CHECK(model.Restoring(eta)[4] == Approx(p.buoyancy * 0.01 * std::sin(-0.2)));
    CHECK(model.PotentialEnergy(Vector6d::Zero()) ==
          Approx(p.buoyancy * -0.01).margin(1e-15));  // B·z_b with z_b = −0.01
  }
  SECTION("finite differences at random poses, CG and CB off the axes") {
    std::mt19937 rng(7);
    for (const Bluerov2Params& p : {Bluerov2Params{}, OffsetParams()}) {
      const Bluerov2Model model(p);
      for (int trial = 0; trial < 50; ++trial) {
        const Vector6d eta = RandomEta(rng);
        const Vector6d g_fd = JacobianEta(eta).transpose() * GradientU(model, eta);
        INFO("eta = " << eta.transpose());
        CHECK((model.Restoring(eta) - g_fd).norm() < 1e-6);
      }
    }
  }
}

TEST_CASE("Power balance: d/dt(T + U) = −nuᵀ D nu + nuᵀ tau (no current)", "[bluerov2][energy]") {
  std::mt19937 rng(11);
  for (const Bluerov2Params& p : {Bluerov2Params{}, OffsetParams()}) {
    const Bluerov2Model model(p);
    for (int trial = 0; trial < 30; ++trial) {
      Vector12d x;
      x << RandomEta(rng), RandomVector6(rng, -1.0, 1.0);
      const Vector6d tau = RandomVector6(rng, -20.0, 20.0);
      const Vector12d dx = model.Derivative(x, tau);
      const Vector6d nu = x.tail<6>();
      const double power = nu.dot(model.MassMatrix() * dx.tail<6>()) +
                           GradientU(model, x.head<6>()).dot(dx.head<6>());
      const double expected = -nu.dot(model.Damping(nu) * nu) + nu.dot(tau);
      CHECK(power == Approx(expected).margin(1e-6));
    }
  }
}

TEST_CASE("Passive stability: released tilted, roll and pitch return to level",
          "[bluerov2][restoring]") {
  // r_g = 0 below r_b = (0, 0, −0.01): righting moment B·BG·sin(angle). Roll has
  // no linear damping in the paper (K_p = 0), only K_p|p| = 1.19, so its decay
  // is algebraic (amplitude ~ 1/t), not exponential.
  const Bluerov2Model model{Bluerov2Params{}};
  Vehicle6State s;
  s.eta[3] = 0.3;
  s.eta[4] = -0.2;
  const double h = 0.01;
  double peak_phi[8] = {}, peak_theta[8] = {};  // per 5-s window over 40 s
  for (int k = 0; k < 4000; ++k) {
    s = model.Step(s, Vector6d::Zero(), h);
    peak_phi[k / 500] = std::max(peak_phi[k / 500], std::abs(s.eta[3]));
    peak_theta[k / 500] = std::max(peak_theta[k / 500], std::abs(s.eta[4]));
  }
  for (int w = 1; w < 8; ++w) {
    INFO("window " << w * 5 << "–" << w * 5 + 5 << " s: |phi| " << peak_phi[w] << ", |theta| "
                   << peak_theta[w]);
    CHECK(peak_phi[w] < peak_phi[w - 1]);  // the oscillation decays
    CHECK(peak_theta[w] < peak_theta[w - 1]);
  }
  // After 30 s (every sample from 30 to 40 s) both are below 0.02 rad:
  // measured 0.0170 (roll) and 6.4e-5 (pitch, which has linear damping M_q).
  CHECK(std::max(peak_phi[6], peak_phi[7]) < 0.02);
  CHECK(std::max(peak_theta[6], peak_theta[7]) < 0.02);
  CHECK(peak_phi[1] < 0.08);     // 0.0709 within 5–10 s
  CHECK(peak_theta[1] < 0.001);  // pitch is nearly dead-beat
  CHECK(std::abs(s.nu[3]) < 0.05);
  // The vehicle is 0.98 N heavy: it sinks, at about 0.025 m/s
  // (33·w + 190·w² = 0.982 N).
  CHECK(s.eta[2] > 0.5);
}

TEST_CASE("Energy T + U decreases monotonically with thrust off", "[bluerov2][energy]") {
  const double h = 0.01;
  Vehicle6State start;
  start.eta << 0.0, 0.0, 0.0, 0.2, -0.1, 0.5;
  start.nu << 0.5, -0.3, 0.2, 0.3, -0.2, 0.4;
  SECTION("paper's vehicle (sinking: U keeps falling as the CG goes down)") {
    const Bluerov2Model model{Bluerov2Params{}};
    Vehicle6State s = start;
    double e_prev = Energy(model, s);
    const double e0 = e_prev;
    for (int sample = 1; sample <= 200; ++sample) {  // 20 s, every 0.1 s
      for (int k = 0; k < 10; ++k) s = model.Step(s, Vector6d::Zero(), h);
      const double e = Energy(model, s);
      INFO("t = " << sample * 0.1 << " s, E = " << e << ", previous " << e_prev);
      CHECK(e <= e_prev + 1e-9 * std::max(1.0, std::abs(e_prev)));
      e_prev = e;
    }
    CHECK(e0 == Approx(2.8457).margin(1e-3));
    CHECK(e0 - e_prev > 4.5);  // 4.72 J dissipated in 20 s
  }
  SECTION("neutrally buoyant: the energy above the level floor falls by > 99.9 %") {
    const Bluerov2Params p = NeutralParams();
    const Bluerov2Model model(p);
    const double e_min = -0.01 * p.weight;  // at rest, level: U = W·z_b
    Vehicle6State s = start;
    double e_prev = Energy(model, s);
    const double excess0 = e_prev - e_min;
    for (int sample = 1; sample <= 200; ++sample) {
      for (int k = 0; k < 10; ++k) s = model.Step(s, Vector6d::Zero(), h);
      const double e = Energy(model, s);
      CHECK(e <= e_prev + 1e-9 * std::max(1.0, std::abs(e_prev)));
      CHECK(e >= e_min);
      e_prev = e;
    }
    CHECK(excess0 == Approx(4.1618).margin(1e-3));
    CHECK((e_prev - e_min) / excess0 < 1e-3);  // measured 1.8e-4
  }
}

TEST_CASE("Constant heave force: terminal speed (Z_w + Z_w|w| |w|)·w = Z + W − B",
          "[bluerov2][terminal]") {
  const Bluerov2Params p;
  const Bluerov2Model model(p);
  Vector6d tau = Vector6d::Zero();
  tau[2] = 20.0;  // N, down
  const double w_ss =
      TerminalSpeed(p.linear_damping[2], p.quadratic_damping[2], 20.0 + p.weight - p.buoyancy);
  CHECK(w_ss == Approx(0.25663).margin(1e-5));
  Vehicle6State s;
  for (int k = 0; k < 3000; ++k) s = model.Step(s, tau, 0.01);  // 30 s
  CHECK(std::abs(s.nu[2] - w_ss) < 0.01 * w_ss);
  CHECK(s.nu[2] == Approx(w_ss).epsilon(1e-9));
  CHECK(s.eta.segment<3>(3).norm() < 1e-12);  // heave alone does not tilt the vehicle
}

TEST_CASE("Constant surge force: terminal speed (X_u + X_u|u| |u|)·u = X", "[bluerov2][terminal]") {
  const Bluerov2Params p;
  const Bluerov2Model model(p);
  Vector6d tau = Vector6d::Zero();
  tau[0] = 30.0;  // N
  const double u_ss = TerminalSpeed(p.linear_damping[0], p.quadratic_damping[0], 30.0);
  CHECK(u_ss == Approx(0.41524).margin(1e-5));
  Vehicle6State s;
  for (int k = 0; k < 3000; ++k) s = model.Step(s, tau, 0.01);
  // Within 1 %: measured −0.18 %. The slow sinking (w ≈ 0.026 m/s) and the
  // Munk moment (X_udot − Z_wdot)·u·w trim the nose up by 0.10 rad, so weight
  // minus buoyancy takes (W − B)·sin(theta) ≈ 0.1 N of the thrust.
  CHECK(std::abs(s.nu[0] - u_ss) < 0.01 * u_ss);
  CHECK(s.eta[4] == Approx(0.100).margin(0.005));
}

TEST_CASE("Ocean current: a neutral vehicle drifts with the water, yawing or not",
          "[bluerov2][current]") {
  Bluerov2Params p = NeutralParams();
  p.current_ned = Vector3d(0.3, -0.2, 0.0);
  const Bluerov2Model model(p);
  Vehicle6State s;
  s.eta[5] = 0.7;
  s.nu[5] = 0.3;  // initial yaw rate: the current turns in the body frame
  for (int k = 0; k < 6000; ++k) s = model.Step(s, Vector6d::Zero(), 0.01);  // 60 s
  const Vector3d v_n = JacobianEta(s.eta).topLeftCorner<3, 3>() * s.nu.head<3>();
  CHECK((v_n - p.current_ned).norm() < 2e-3);  // measured 1.6e-3, yaw rate 0.006 rad/s left
  // At rest relative to the water the derivative is zero: nu_r = 0.
  Vector12d x = Vector12d::Zero();
  x[5] = 1.0;  // heading
  x.segment<3>(6) = JacobianEta(x.head<6>()).topLeftCorner<3, 3>().transpose() * p.current_ned;
  const Vector12d dx = model.Derivative(x, Vector6d::Zero());
  CHECK(dx.tail<6>().norm() < 1e-14);
  CHECK((dx.head<3>() - p.current_ned).norm() < 1e-15);
}

TEST_CASE("Step: non-finite tau is treated as zero, phi and psi are wrapped", "[bluerov2][step]") {
  const Bluerov2Model model{Bluerov2Params{}};
  Vehicle6State s;
  s.nu << 0.2, 0.1, 0.0, 0.0, 0.0, 0.5;
  Vector6d bad = Vector6d::Zero();
  bad[0] = kNaN;
  bad[5] = kInf;
  const Vehicle6State a = model.Step(s, bad, 0.05);
  const Vehicle6State b = model.Step(s, Vector6d::Zero(), 0.05);
  CHECK(a.eta == b.eta);
  CHECK(a.nu == b.nu);
  CHECK(a.nu.allFinite());
  Vector6d partial = Vector6d::Zero();
  partial[1] = kNaN;
  partial[2] = 10.0;
  Vector6d clean = Vector6d::Zero();
  clean[2] = 10.0;
  CHECK(model.Step(s, partial, 0.05).nu == model.Step(s, clean, 0.05).nu);

  Vehicle6State rolling;
  rolling.eta[3] = std::numbers::pi - 0.001;
  rolling.nu[3] = 0.5;
  const double phi = model.Step(rolling, Vector6d::Zero(), 0.01).eta[3];
  CHECK(phi < -std::numbers::pi + 0.01);  // wrapped through +pi
  CHECK(phi > -std::numbers::pi);
  Vehicle6State turning;
  turning.eta[5] = -std::numbers::pi + 0.001;
  turning.nu[5] = -0.5;
  const double psi = model.Step(turning, Vector6d::Zero(), 0.01).eta[5];
  CHECK(psi > std::numbers::pi - 0.01);  // wrapped through −pi
  CHECK(psi <= std::numbers::pi);
}

TEST_CASE("Thrust allocation: T has rank 6 and T·T⁺ = I", "[bluerov2][allocation]") {
  const Bluerov2Params p;
  const ThrusterAllocation alloc(p);
  const Matrix68d& t = alloc.Configuration();
  // Column 1: front right, d = (1, −1, 0)/√2 at r = (0.156, 0.111, 0.085).
  const Vector3d d1(kSqrtHalf, -kSqrtHalf, 0.0);
  CHECK((t.col(0).head<3>() - d1).norm() < 1e-15);
  CHECK((t.col(0).tail<3>() - Vector3d(0.156, 0.111, 0.085).cross(d1)).norm() < 1e-15);
  CHECK(t(5, 0) == Approx(-(0.156 + 0.111) * kSqrtHalf));  // yaw arm 0.1888 m
  // Column 5: vertical, pushing up, at (0.12, 0.218, 0): K = −0.218, M = 0.12.
  CHECK((t.col(4) - (Vector6d() << 0, 0, -1, -0.218, 0.12, 0).finished()).norm() < 1e-15);
  const Eigen::JacobiSVD<Matrix68d> svd(t);
  CHECK(svd.rank() == 6);
  CHECK(svd.singularValues().minCoeff() > 0.2);  // well conditioned
  CHECK((t * alloc.PseudoInverse() - Matrix6d::Identity()).norm() < 1e-12);

  // A layout with every thruster vertical cannot act in surge: rejected.
  Bluerov2Params flat = p;
  for (int k = 0; k < 8; ++k) flat.thruster_directions_b.col(k) = Vector3d::UnitZ();
  CHECK_THROWS_AS(ThrusterAllocation(flat), std::invalid_argument);
}

TEST_CASE("Thrust allocation: Capacity, exact reproduction, uniform scaling",
          "[bluerov2][allocation]") {
  const Bluerov2Params p;
  const ThrusterAllocation alloc(p);
  const Vector6d cap = alloc.Capacity();
  // Surge and sway: the four horizontal thrusters at 45° each give X/(4·cos 45°),
  // two of them in reverse: 4·cos45°·40.2 = 113.70 N. Heave: four vertical
  // thrusters, one sign in reverse: 4·40.2 = 160.8 N. Yaw: arm
  // (0.156 + 0.111)·cos45° = 0.1888 m, 4·0.1888·40.2 = 30.36 N·m. Roll and
  // pitch mix both groups (values from this layout).
  CHECK(cap[0] == Approx(4.0 * kSqrtHalf * 40.2));
  CHECK(cap[1] == Approx(4.0 * kSqrtHalf * 40.2));
  CHECK(cap[2] == Approx(4.0 * 40.2));
  CHECK(cap[3] == Approx(35.054).margin(1e-3));
  CHECK(cap[4] == Approx(19.296).margin(1e-3));
  CHECK(cap[5] == Approx(4.0 * 0.267 * kSqrtHalf * 40.2));

  SECTION("pure axis requests up to Capacity are reproduced exactly") {
    for (int axis = 0; axis < 6; ++axis) {
      for (double scale : {-1.0, -0.9, -0.3, 0.3, 0.9, 1.0}) {
        Vector6d tau = Vector6d::Zero();
        tau[axis] = scale * cap[axis];
        const Vector8d f = alloc.Allocate(tau);
        INFO("axis " << axis << ", tau = " << tau[axis]);
        CHECK((alloc.Applied(f) - tau).norm() < 1e-9);
        CHECK(MaxRatio(p, f) <= 1.0 + 1e-12);
        CHECK((f - alloc.PseudoInverse() * tau).norm() < 1e-12);  // minimum norm, unscaled
      }
      Vector6d at_cap = Vector6d::Zero();
      at_cap[axis] = cap[axis];
      const double r_pos = MaxRatio(p, alloc.Allocate(at_cap));
      const double r_neg = MaxRatio(p, alloc.Allocate(-at_cap));
      CHECK(std::max(r_pos, r_neg) == Approx(1.0).epsilon(1e-12));  // the limit binds
    }
  }
  SECTION("combined request within limits is reproduced exactly") {
    const Vector6d tau = (Vector6d() << 30.0, -20.0, 40.0, 3.0, -2.0, 5.0).finished();
    const Vector8d f = alloc.Allocate(tau);
    CHECK(MaxRatio(p, f) < 1.0);
    CHECK((alloc.Applied(f) - tau).norm() < 1e-9);
  }
  SECTION("huge surge saturates: largest thrust at its limit, direction kept") {
    Vector6d tau = Vector6d::Zero();
    tau[0] = 1e4;
    const Vector8d f = alloc.Allocate(tau);
    CHECK(MaxRatio(p, f) == Approx(1.0).epsilon(1e-12));
    const Vector6d applied = alloc.Applied(f);
    CHECK(applied[0] == Approx(cap[0]));  // 113.70 N, the forward surge limit
    CHECK((applied.normalized() - tau.normalized()).norm() < 1e-12);
    CHECK((f.array() <= p.thrust_fwd_max.array()).all());
    CHECK((f.array() >= -p.thrust_rev_max.array()).all());
  }
  SECTION("huge mixed request keeps the direction of tau") {
    const Vector6d tau = (Vector6d() << 500.0, -300.0, 800.0, 40.0, -60.0, 90.0).finished();
    const Vector8d f = alloc.Allocate(tau);
    CHECK(MaxRatio(p, f) == Approx(1.0).epsilon(1e-12));
    const Vector6d applied = alloc.Applied(f);
    CHECK((applied.normalized() - tau.normalized()).norm() < 1e-12);
    CHECK(applied.norm() < tau.norm());
  }
  SECTION("non-finite entries count as zero") {
    const Vector6d all_bad = (Vector6d() << kNaN, kInf, -kInf, kNaN, kNaN, kInf).finished();
    CHECK(alloc.Allocate(all_bad) == Vector8d::Zero());
    Vector6d some_bad = Vector6d::Zero();
    some_bad[0] = kNaN;
    some_bad[1] = 10.0;
    Vector6d clean = Vector6d::Zero();
    clean[1] = 10.0;
    CHECK(alloc.Allocate(some_bad) == alloc.Allocate(clean));
    CHECK((alloc.Applied(alloc.Allocate(some_bad)) - clean).norm() < 1e-12);
  }
}

}  // namespace
}  // namespace shoal
