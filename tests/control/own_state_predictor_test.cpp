// SPDX-License-Identifier: Apache-2.0
// Tests of the own-state delay compensation (common/control/own_state_predictor.hpp):
// the closed form per held command against hand-computed answers, several
// held commands against a fine RK4 integration of the same piecewise-constant
// model, saturation, quadratic damping, the command history (Withhold, Reset,
// replacement, non-finite commands, wrap-around), the rejected inputs, the
// heading wrap and the model's validation.

#include "control/own_state_predictor.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

namespace shoal {
namespace {

using Catch::Matchers::Contains;
constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using Commands = std::vector<std::pair<double, Vector3d>>;  // (t_s, tau), time order

struct State {
  double psi = 0.0;
  Vector3d nu = Vector3d::Zero();
};

struct Reference {
  State x;
  Vector3d max_abs_nu = Vector3d::Zero();      // along the trajectory
  Vector3d max_abs_nu_dot = Vector3d::Zero();  // along the trajectory
};

/// The model integrated independently of the predictor: RK4 with steps of at
/// most dt, the step grid broken at every command time, the damping evaluated
/// at every stage (not frozen), tau clamped to tau_max, zero thrust before the
/// first command.
Reference Integrate(const OwnModel& m, const Commands& cmds, double t0, double psi0,
                    const Vector3d& nu0, double t1, double dt = 1e-5) {
  auto tau_at = [&](double t) -> Vector3d {
    Vector3d tau = Vector3d::Zero();
    for (const auto& [tc, u] : cmds)
      if (tc <= t + 1e-12) tau = u;
    return tau.cwiseMax(-m.tau_max).cwiseMin(m.tau_max);
  };
  auto nu_dot = [&](const Vector3d& nu, const Vector3d& f) -> Vector3d {
    Vector3d out;
    for (int k = 0; k < 3; ++k) {
      const double d = m.damping_linear[k] + m.damping_quadratic[k] * std::abs(nu[k]);
      out[k] = (f[k] - d * nu[k]) / m.mass_diag[k];
    }
    return out;
  };
  std::vector<double> breaks{t0};
  for (const auto& c : cmds)
    if (c.first > t0 && c.first < t1) breaks.push_back(c.first);
  breaks.push_back(t1);

  Reference r;
  State& x = r.x;
  x.psi = psi0;
  x.nu = nu0;
  auto track = [&](const Vector3d& f) {
    r.max_abs_nu = r.max_abs_nu.cwiseMax(x.nu.cwiseAbs());
    r.max_abs_nu_dot = r.max_abs_nu_dot.cwiseMax(nu_dot(x.nu, f).cwiseAbs());
  };
  for (std::size_t s = 0; s + 1 < breaks.size(); ++s) {
    const double len = breaks[s + 1] - breaks[s];
    const Vector3d f = tau_at(breaks[s]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / dt)));
    const double h = len / n;
    track(f);
    for (int i = 0; i < n; ++i) {
      const Vector3d k1 = nu_dot(x.nu, f);
      const Vector3d k2 = nu_dot(x.nu + 0.5 * h * k1, f);
      const Vector3d k3 = nu_dot(x.nu + 0.5 * h * k2, f);
      const Vector3d k4 = nu_dot(x.nu + h * k3, f);
      // ψ̇ = r: its RK4 stages are the r of the ν stages.
      const double r1 = x.nu[2], r2 = x.nu[2] + 0.5 * h * k1[2], r3 = x.nu[2] + 0.5 * h * k2[2],
                   r4 = x.nu[2] + h * k3[2];
      x.psi += h / 6.0 * (r1 + 2 * r2 + 2 * r3 + r4);
      x.nu += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      track(f);
    }
  }
  return r;
}

OwnStatePredictor With(const OwnModel& m, const Commands& cmds) {
  OwnStatePredictor p(m);
  for (const auto& [t, tau] : cmds) p.Record(t, tau);
  return p;
}

/// Prediction that must succeed.
State Predicted(const OwnStatePredictor& p, double t0, double psi0, const Vector3d& nu0,
                double t1) {
  State s;
  const bool ok = p.Predict(t0, psi0, nu0, t1, s.psi, s.nu);
  REQUIRE(ok);
  return s;
}

/// The predictor and the reference agree to well below any physical effect
/// (the reference's RK4 error at 10 µs steps is ~1e-20; rounding ~1e-13).
void CheckClose(const State& got, const State& want, double rel = 1e-10, double abs = 1e-12) {
  CHECK(got.psi == Approx(WrapAngle(want.psi)).epsilon(rel).margin(abs));
  for (int k = 0; k < 3; ++k) CHECK(got.nu[k] == Approx(want.nu[k]).epsilon(rel).margin(abs));
}

/// The closed form of the header, one held command, linear damping.
State ClosedForm(const OwnModel& m, double psi0, const Vector3d& nu0, const Vector3d& tau,
                 double h) {
  State s;
  s.psi = psi0;
  for (int k = 0; k < 3; ++k) {
    const double d = m.damping_linear[k], a = d / m.mass_diag[k];
    const double f = std::clamp(tau[k], -m.tau_max[k], m.tau_max[k]);
    const double ss = f / d, e = std::exp(-a * h);
    s.nu[k] = ss + (nu0[k] - ss) * e;
    if (k == 2) s.psi += ss * h + (nu0[k] - ss) * (1.0 - e) / a;
  }
  return s;
}

}  // namespace

TEST_CASE("own state: one held command with linear damping is the closed form", "[own_state]") {
  const OwnModel m;  // the BlueROV2 Heavy's 3-DOF model
  const Vector3d nu0(0.2, -0.1, 0.05), tau(10.0, 5.0, 0.5);
  const double psi0 = 0.3, h = 0.05;
  OwnStatePredictor p(m);
  p.Record(1.0, tau);
  const State s = Predicted(p, 1.0, psi0, nu0, 1.0 + h);

  // By hand, surge: a = 28.27/12.81, ν_ss = 10/28.27.
  const double a_u = 28.27 / 12.81, ss_u = 10.0 / 28.27;
  CHECK(s.nu[0] == Approx(ss_u + (0.2 - ss_u) * std::exp(-a_u * h)).epsilon(1e-12));
  // Sway: a = 134.74/20.01, ν_ss = 5/134.74.
  const double a_v = 134.74 / 20.01, ss_v = 5.0 / 134.74;
  CHECK(s.nu[1] == Approx(ss_v + (-0.1 - ss_v) * std::exp(-a_v * h)).epsilon(1e-12));
  // Yaw: a = 0.07/0.12, r_ss = 0.5/0.07; ψ = ψ0 + r_ss h + (r0 − r_ss)(1 − e^{−ah})/a.
  const double a_r = 0.07 / 0.12, ss_r = 0.5 / 0.07, e_r = std::exp(-a_r * h);
  CHECK(s.nu[2] == Approx(ss_r + (0.05 - ss_r) * e_r).epsilon(1e-12));
  CHECK(s.psi == Approx(psi0 + ss_r * h + (0.05 - ss_r) * (1.0 - e_r) / a_r).epsilon(1e-12));
  // Not a trivial answer: the command moved every axis visibly.
  CHECK(std::abs(s.nu[0] - nu0[0]) > 1e-2);
  CHECK(std::abs(s.nu[2] - nu0[2]) > 1e-1);
  // And the closed form is the solution of the model (independent integration).
  CheckClose(s, Integrate(m, {{1.0, tau}}, 1.0, psi0, nu0, 1.0 + h).x);
}

TEST_CASE("own state: zero damping is constant acceleration", "[own_state]") {
  OwnModel m;
  m.damping_linear.setZero();
  m.damping_quadratic.setZero();
  const Vector3d nu0(0.3, -0.2, 0.1), tau(12.0, -6.0, 1.5);
  const double psi0 = -0.7, h = 0.04;
  OwnStatePredictor p(m);
  p.Record(0.0, tau);
  const State s = Predicted(p, 0.0, psi0, nu0, h);
  for (int k = 0; k < 3; ++k)
    CHECK(s.nu[k] == Approx(nu0[k] + tau[k] * h / m.mass_diag[k]).epsilon(1e-12));
  CHECK(s.psi == Approx(psi0 + 0.1 * h + 0.5 * 1.5 / 0.12 * h * h).epsilon(1e-12));
}

TEST_CASE("own state: several held commands match a fine integration", "[own_state]") {
  const OwnModel m;
  // Commands every 10 ms, each axis changing (one sign change per axis).
  const Commands cmds{{0.00, {20.0, 8.0, 1.0}},
                      {0.01, {-15.0, 12.0, -2.0}},
                      {0.02, {30.0, -10.0, 3.0}},
                      {0.03, {5.0, 0.0, -3.5}},
                      {0.04, {-25.0, 18.0, 0.5}}};
  const OwnStatePredictor p = With(m, cmds);
  const Vector3d nu0(0.4, 0.1, -0.3);
  const double psi0 = 1.2;

  SECTION("from a record to past the last one") {
    const State s = Predicted(p, 0.0, psi0, nu0, 0.055);
    CheckClose(s, Integrate(m, cmds, 0.0, psi0, nu0, 0.055).x);
    // The commands mattered: zero thrust ends elsewhere.
    const State coast = Integrate(m, {}, 0.0, psi0, nu0, 0.055).x;
    CHECK(std::abs(s.nu[1] - coast.nu[1]) > 1e-2);
    CHECK(std::abs(s.nu[2] - coast.nu[2]) > 5e-2);
  }
  SECTION("from the middle of a held interval to the middle of another") {
    // t0 = 15 ms: the command of 10 ms is in force for 5 ms, then 20 ms, 30 ms.
    const State s = Predicted(p, 0.015, psi0, nu0, 0.037);
    CheckClose(s, Integrate(m, cmds, 0.015, psi0, nu0, 0.037).x);
  }
  SECTION("within one held interval") {
    const State s = Predicted(p, 0.021, psi0, nu0, 0.028);
    CheckClose(s, ClosedForm(m, psi0, nu0, cmds[2].second, 0.007));
  }
  SECTION("commands before t0: only the one in force at t0 counts") {
    // From 25 ms on, only the commands of 20 ms and later act; the earlier
    // ones (very different) do not enter.
    const Commands late{cmds[2], cmds[3], cmds[4]};
    const State s = Predicted(p, 0.025, psi0, nu0, 0.05);
    CheckClose(s, Predicted(With(m, late), 0.025, psi0, nu0, 0.05));
    CheckClose(s, Integrate(m, late, 0.025, psi0, nu0, 0.05).x);
  }
}

TEST_CASE("own state: before the first record the thrust is zero", "[own_state]") {
  const OwnModel m;
  const Vector3d nu0(0.5, -0.2, 0.4);
  const double psi0 = 0.1;
  SECTION("no record at all: free decay") {
    const OwnStatePredictor p(m);
    const State s = Predicted(p, 2.0, psi0, nu0, 2.05);
    CheckClose(s, ClosedForm(m, psi0, nu0, Vector3d::Zero(), 0.05));
    CHECK(s.nu[0] == Approx(0.5 * std::exp(-28.27 / 12.81 * 0.05)).epsilon(1e-12));
  }
  SECTION("records starting after t0") {
    const Commands cmds{{0.10, {30.0, 10.0, 2.0}}, {0.11, {-10.0, -5.0, -1.0}}};
    const OwnStatePredictor p = With(m, cmds);
    const State s = Predicted(p, 0.05, psi0, nu0, 0.13);
    // Zero thrust 50–100 ms, then the two commands.
    CheckClose(s, Integrate(m, cmds, 0.05, psi0, nu0, 0.13).x);
    // Ending before the first record: only the free decay.
    CheckClose(Predicted(p, 0.05, psi0, nu0, 0.09),
               ClosedForm(m, psi0, nu0, Vector3d::Zero(), 0.04));
  }
}

TEST_CASE("own state: a command beyond tau_max acts as tau_max", "[own_state]") {
  const OwnModel m;  // tau_max (40, 20, 4)
  const Vector3d nu0(0.1, 0.2, -0.1);
  const OwnStatePredictor over = With(m, {{0.0, {100.0, -50.0, 10.0}}});
  const OwnStatePredictor at = With(m, {{0.0, {40.0, -20.0, 4.0}}});
  const State s = Predicted(over, 0.0, 0.0, nu0, 0.05);
  CheckClose(s, Predicted(at, 0.0, 0.0, nu0, 0.05), 1e-15, 0.0);
  CheckClose(s, ClosedForm(m, 0.0, nu0, {40.0, -20.0, 4.0}, 0.05));
  // The unclamped command would have gone visibly further (surge by ~0.4 m/s).
  OwnModel loose = m;
  loose.tau_max = Vector3d::Constant(1e6);
  const State unclamped =
      Predicted(With(loose, {{0.0, {100.0, -50.0, 10.0}}}), 0.0, 0.0, nu0, 0.05);
  CHECK(unclamped.nu[0] - s.nu[0] > 0.1);
}

TEST_CASE("own state: quadratic damping against a fine integration", "[own_state]") {
  OwnModel m;
  m.damping_quadratic = Vector3d(40.0, 150.0, 0.3);
  const Vector3d nu0(1.0, -0.4, 1.2);
  const double psi0 = 0.2, T = 0.05, h = 0.001;
  // A command every 1 ms (inside the limits, so only the damping is at stake).
  Commands cmds;
  for (int k = 0; k < 50; ++k) {
    cmds.push_back({k * h, Vector3d(-30.0 + 20.0 * std::sin(0.2 * k), 15.0 * std::cos(0.3 * k),
                                    3.0 * std::sin(0.1 * k))});
  }
  const State s = Predicted(With(m, cmds), 0.0, psi0, nu0, T);
  const Reference ref = Integrate(m, cmds, 0.0, psi0, nu0, T);

  // Why this tolerance: the predictor freezes d = dL + dQ|ν| at the start of
  // each 1 ms interval. Within an interval |ν| moves by at most max|ν̇|·h, so
  // the damping force is off by at most dQ·max|ν̇|·h·max|ν|, i.e. ν̇ by that
  // over m; over T that accumulates to at most
  //   bound_k = dQ_k/m_k · max|ν̇_k| · max|ν_k| · h · T
  // (first order in h; the damping itself only shrinks the error). With
  // these numbers the bound is 1.2e-3 m/s (surge), 7e-4 m/s (sway), 5.6e-3
  // rad/s (yaw) and the predictor is off by 3.3e-4, 1.3e-4, 2.1e-4: about a
  // quarter of the bound in surge and sway. Leaving the quadratic term out
  // is off by 0.10 m/s, 0.03 m/s, 0.23 rad/s (checked below).
  Vector3d bound;
  for (int k = 0; k < 3; ++k) {
    bound[k] =
        m.damping_quadratic[k] / m.mass_diag[k] * ref.max_abs_nu_dot[k] * ref.max_abs_nu[k] * h * T;
    INFO("axis " << k << ": predicted " << s.nu[k] << ", fine " << ref.x.nu[k] << ", bound "
                 << bound[k]);
    CHECK(std::abs(s.nu[k] - ref.x.nu[k]) <= bound[k]);
  }
  // ψ is the integral of r: off by at most the yaw bound times T.
  CHECK(std::abs(s.psi - ref.x.psi) <= bound[2] * T);

  // Meaningful: leaving the quadratic term out is off by far more.
  OwnModel linear = m;
  linear.damping_quadratic.setZero();
  const State lin = Predicted(With(linear, cmds), 0.0, psi0, nu0, T);
  for (int k = 0; k < 3; ++k) {
    INFO("axis " << k);
    CHECK(std::abs(lin.nu[k] - ref.x.nu[k]) > 20.0 * bound[k]);
  }
}

TEST_CASE("own state: Withhold zeroes the last command", "[own_state]") {
  const OwnModel m;
  const Vector3d a(20.0, -8.0, 1.5), b(-30.0, 15.0, -3.0), nu0(0.3, 0.1, 0.2);
  OwnStatePredictor p(m);
  p.Record(0.00, a);
  p.Record(0.01, b);
  p.Withhold();  // b never went out: zero thrust from 10 ms
  const State s = Predicted(p, 0.0, 0.5, nu0, 0.03);
  CheckClose(s, Integrate(m, {{0.0, a}, {0.01, Vector3d::Zero()}}, 0.0, 0.5, nu0, 0.03).x);
  // a is kept: not the same as coasting from 0.
  const State coast = Integrate(m, {}, 0.0, 0.5, nu0, 0.03).x;
  CHECK(std::abs(s.nu[0] - coast.nu[0]) > 1e-2);
  // The next record is held as usual.
  p.Record(0.02, b);
  CheckClose(Predicted(p, 0.0, 0.5, nu0, 0.03),
             Integrate(m, {{0.0, a}, {0.01, Vector3d::Zero()}, {0.02, b}}, 0.0, 0.5, nu0, 0.03).x);
  // Withhold on an empty history does nothing (no crash, still zero thrust).
  OwnStatePredictor empty(m);
  empty.Withhold();
  CheckClose(Predicted(empty, 0.0, 0.5, nu0, 0.03),
             ClosedForm(m, 0.5, nu0, Vector3d::Zero(), 0.03));
}

TEST_CASE("own state: Reset forgets every command", "[own_state]") {
  const OwnModel m;
  const Vector3d a(20.0, -8.0, 1.5), b(-30.0, 15.0, -3.0), nu0(0.3, 0.1, 0.2);
  OwnStatePredictor p(m);
  for (int k = 0; k < 10; ++k) p.Record(1.0 + 0.01 * k, a);
  p.Reset();
  CheckClose(Predicted(p, 1.0, 0.0, nu0, 1.05), ClosedForm(m, 0.0, nu0, Vector3d::Zero(), 0.05));
  // After the reset time may start over (earlier than the forgotten records):
  // zero thrust until the new record at 0.5 s, then b. (Had the records of
  // 1.0–1.09 s been kept, the one at 0.5 s would have replaced the newest and
  // 0.45 s would lie before the oldest: zero thrust throughout.)
  p.Record(0.5, b);
  CheckClose(Predicted(p, 0.45, 0.0, nu0, 0.55), Integrate(m, {{0.5, b}}, 0.45, 0.0, nu0, 0.55).x);
  CheckClose(Predicted(p, 0.5, 0.0, nu0, 0.55), ClosedForm(m, 0.0, nu0, b, 0.05));
}

TEST_CASE("own state: a record not after the newest replaces it", "[own_state]") {
  const OwnModel m;
  const Vector3d a(20.0, -8.0, 1.5), b(-30.0, 15.0, -3.0), c(10.0, 10.0, 2.5), d(-5.0, 3.0, -1.0);
  const Vector3d nu0(0.3, 0.1, 0.2);
  SECTION("the same time: the step computed twice") {
    OwnStatePredictor p(m);
    p.Record(0.00, a);
    p.Record(0.01, b);
    p.Record(0.01, c);  // replaces b
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03),
               Integrate(m, {{0.0, a}, {0.01, c}}, 0.0, 0.0, nu0, 0.03).x);
  }
  SECTION("an earlier time: replaces the newest, at the new time") {
    OwnStatePredictor p(m);
    p.Record(0.00, a);
    p.Record(0.01, b);
    p.Record(0.005, d);  // replaces b; d is held from 5 ms
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03),
               Integrate(m, {{0.0, a}, {0.005, d}}, 0.0, 0.0, nu0, 0.03).x);
  }
  SECTION("a time before the command ahead of the newest is ignored: the order holds") {
    OwnStatePredictor p(m);
    p.Record(0.00, a);
    p.Record(0.01, b);
    p.Record(-0.5, c);
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03),
               Integrate(m, {{0.0, a}, {0.01, b}}, 0.0, 0.0, nu0, 0.03).x);
  }
  SECTION("a non-finite time is ignored") {
    OwnStatePredictor p(m);
    p.Record(0.00, a);
    p.Record(kNaN, b);
    p.Record(kInf, b);
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03), ClosedForm(m, 0.0, nu0, a, 0.03));
  }
}

TEST_CASE("own state: a non-finite command counts as zero thrust", "[own_state]") {
  const OwnModel m;
  const Vector3d nu0(0.3, 0.1, 0.2);
  const State coast = ClosedForm(m, 0.0, nu0, Vector3d::Zero(), 0.03);
  SECTION("every entry non-finite") {
    const OwnStatePredictor p = With(m, {{0.0, {kNaN, kInf, -kInf}}});
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03), coast);
  }
  SECTION("as a replacement of the newest") {
    OwnStatePredictor p(m);
    p.Record(0.0, {20.0, 10.0, 2.0});
    p.Record(0.0, {kNaN, kNaN, kNaN});
    CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03), coast);
  }
}

// As the plant (VehicleModel::Saturate, bluerov2 Sanitized): only the
// non-finite entries are zeroed, the others applied.
TEST_CASE("own state: only the non-finite entries of a command count as zero", "[own_state]") {
  const OwnModel m;
  const Vector3d nu0(0.3, 0.1, 0.2);
  const OwnStatePredictor p = With(m, {{0.0, {kNaN, 10.0, 2.0}}});
  CheckClose(Predicted(p, 0.0, 0.0, nu0, 0.03), ClosedForm(m, 0.0, nu0, {0.0, 10.0, 2.0}, 0.03));
}

TEST_CASE("own state: rejected inputs leave the sample unchanged", "[own_state]") {
  const OwnModel m;
  const OwnStatePredictor p = With(m, {{0.0, {20.0, 10.0, 2.0}}});
  const Vector3d nu0(0.3, 0.1, 0.2);
  struct Case {
    const char* what;
    double t0, psi0;
    Vector3d nu0;
    double t1;
  };
  const Case cases[] = {
      {"t1 == t0", 0.01, 0.4, nu0, 0.01},
      {"t1 < t0", 0.02, 0.4, nu0, 0.01},
      {"NaN t0", kNaN, 0.4, nu0, 0.03},
      {"NaN t1", 0.0, 0.4, nu0, kNaN},
      {"NaN psi", 0.0, kNaN, nu0, 0.03},
      {"NaN nu", 0.0, 0.4, Vector3d(0.3, kNaN, 0.2), 0.03},
      {"infinite nu", 0.0, 0.4, Vector3d(0.3, 0.1, kInf), 0.03},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    double psi = -99.0;
    Vector3d nu(-99.0, -99.0, -99.0);
    CHECK_FALSE(p.Predict(c.t0, c.psi0, c.nu0, c.t1, psi, nu));
    if (std::isnan(c.psi0)) {
      CHECK(std::isnan(psi));
    } else {
      CHECK(psi == c.psi0);
    }
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(c.nu0[k])) {
        CHECK(nu[k] == c.nu0[k]);
      } else {
        CHECK(std::isnan(nu[k]) == std::isnan(c.nu0[k]));
        CHECK(std::isinf(nu[k]) == std::isinf(c.nu0[k]));
      }
    }
  }
  // The same inputs with t1 > t0 do move the state (the rejections are not vacuous).
  double psi = 0.0;
  Vector3d nu;
  CHECK(p.Predict(0.0, 0.4, nu0, 0.03, psi, nu));
  CHECK(std::abs(psi - 0.4) > 1e-3);
}

TEST_CASE("own state: the heading wraps into the half-open interval from -pi to pi",
          "[own_state]") {
  const OwnModel m;
  const OwnStatePredictor p = With(m, {{0.0, {0.0, 0.0, 4.0}}});
  SECTION("past +pi") {
    const Vector3d nu0(0.0, 0.0, 2.0);
    const State s = Predicted(p, 0.0, 3.1, nu0, 0.05);
    const double unwrapped = ClosedForm(m, 3.1, nu0, {0.0, 0.0, 4.0}, 0.05).psi;
    REQUIRE(unwrapped > kPi);
    CHECK(s.psi == Approx(unwrapped - 2.0 * kPi).epsilon(1e-12));
    CHECK(s.psi > -kPi);
    CHECK(s.psi <= kPi);
  }
  SECTION("past -pi") {
    const OwnStatePredictor q = With(m, {{0.0, {0.0, 0.0, -4.0}}});
    const Vector3d nu0(0.0, 0.0, -2.0);
    const State s = Predicted(q, 0.0, -3.1, nu0, 0.05);
    const double unwrapped = ClosedForm(m, -3.1, nu0, {0.0, 0.0, -4.0}, 0.05).psi;
    REQUIRE(unwrapped < -kPi);
    CHECK(s.psi == Approx(unwrapped + 2.0 * kPi).epsilon(1e-12));
    CHECK(s.psi > -kPi);
  }
  SECTION("-pi itself comes out as +pi") {
    const OwnStatePredictor still(m);
    const State s = Predicted(still, 0.0, -kPi, Vector3d::Zero(), 0.05);
    CHECK(s.psi == kPi);
  }
  SECTION("a heading given unwrapped comes out wrapped") {
    const OwnStatePredictor still(m);
    const State s = Predicted(still, 0.0, 0.5 + 4.0 * kPi, Vector3d::Zero(), 0.05);
    CHECK(s.psi == Approx(0.5).epsilon(1e-12));
  }
}

TEST_CASE("own state: the model is validated", "[own_state]") {
  SECTION("a valid model constructs") { CHECK_NOTHROW(OwnStatePredictor(OwnModel{})); }
  SECTION("zero mass") {
    OwnModel m;
    m.mass_diag[1] = 0.0;
    CHECK_THROWS_AS(m.Validate(), std::invalid_argument);
    CHECK_THROWS_WITH(m.Validate(), Contains("mass_diag[1]") && Contains("positive"));
    CHECK_THROWS_WITH(OwnStatePredictor(m), Contains("mass_diag[1]"));
  }
  SECTION("negative linear damping") {
    OwnModel m;
    m.damping_linear[0] = -1.0;
    CHECK_THROWS_AS(m.Validate(), std::invalid_argument);
    CHECK_THROWS_WITH(m.Validate(), Contains("damping_linear[0]") && Contains("-1"));
  }
  SECTION("negative quadratic damping") {
    OwnModel m;
    m.damping_quadratic[2] = -0.5;
    CHECK_THROWS_AS(m.Validate(), std::invalid_argument);
    CHECK_THROWS_WITH(m.Validate(), Contains("damping_quadratic[2]"));
  }
  SECTION("NaN tau_max") {
    OwnModel m;
    m.tau_max[2] = kNaN;
    CHECK_THROWS_AS(m.Validate(), std::invalid_argument);
    CHECK_THROWS_WITH(m.Validate(), Contains("tau_max[2]"));
  }
  SECTION("zero damping is allowed") {
    OwnModel m;
    m.damping_linear.setZero();
    CHECK_NOTHROW(m.Validate());
  }
}

TEST_CASE("own state: a prediction from before the kept history", "[own_state]") {
  const OwnModel m;
  constexpr int kN = OwnStatePredictor::kHistory + 44;  // 300 records, 44 dropped
  Commands cmds;
  for (int k = 0; k < kN; ++k) {
    cmds.push_back({0.01 * k, Vector3d(30.0 * std::sin(0.05 * k), 15.0 * std::cos(0.07 * k),
                                       3.0 * std::sin(0.11 * k))});
  }
  const OwnStatePredictor p = With(m, cmds);
  const Commands kept(cmds.end() - OwnStatePredictor::kHistory, cmds.end());
  const double oldest = kept.front().first;  // 0.44 s
  REQUIRE(oldest == Approx(0.44));
  const Vector3d nu0(0.2, -0.1, 0.3);

  // Within the kept history: exact as before.
  CheckClose(Predicted(p, 1.005, 0.0, nu0, 1.043), Integrate(m, cmds, 1.005, 0.0, nu0, 1.043).x);

  // From 0.1 s, before the oldest kept record: it still predicts, finite,
  // and the kept commands act from their times on.
  const State s = Predicted(p, 0.1, 0.0, nu0, 0.6);
  CHECK(std::isfinite(s.psi));
  CHECK(s.nu.allFinite());
  CHECK(s.psi > -kPi);
  CHECK(s.psi <= kPi);
  const State coast = ClosedForm(m, 0.0, nu0, Vector3d::Zero(), 0.5);
  CHECK(std::abs(s.nu[2] - coast.nu[2]) > 0.1);  // the kept commands acted
  const State from_oldest = Predicted(p, oldest, 0.0, nu0, 0.6);
  CheckClose(from_oldest, Integrate(m, kept, oldest, 0.0, nu0, 0.6).x);
}

// What the command in force before the oldest kept record is once the
// history has wrapped: the oldest kept one (it stands in for the forgotten
// ones, all of which were sent), not zero thrust (which holds only before
// the first record of all).
TEST_CASE("own state: before the kept history the oldest kept command is in force", "[own_state]") {
  const OwnModel m;
  constexpr int kN = OwnStatePredictor::kHistory + 44;
  Commands cmds;
  for (int k = 0; k < kN; ++k) {
    cmds.push_back({0.01 * k, Vector3d(30.0 * std::sin(0.05 * k), 15.0 * std::cos(0.07 * k),
                                       3.0 * std::sin(0.11 * k))});
  }
  const OwnStatePredictor p = With(m, cmds);
  Commands stand_in(cmds.end() - OwnStatePredictor::kHistory, cmds.end());
  stand_in.front().first = 0.1;  // the oldest kept command from t0 on
  const Vector3d nu0(0.2, -0.1, 0.3);
  CheckClose(Predicted(p, 0.1, 0.0, nu0, 0.6), Integrate(m, stand_in, 0.1, 0.0, nu0, 0.6).x);
}

}  // namespace shoal
