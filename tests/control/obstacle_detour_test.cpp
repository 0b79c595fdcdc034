// SPDX-License-Identifier: Apache-2.0
// Tests of the obstacle detour (common/control/obstacle_detour.hpp, Algorithm
// 1): the Bézier offset profile (values, C¹ joins, midpoints), the plan for the
// paper's obstacle at (15, 9), and the detoured reference (position, heading,
// velocity and heading rate consistent with each other).

#include "control/obstacle_detour.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

namespace shoal {
namespace {

constexpr double kPi = std::numbers::pi;
const std::array<Vector2d, 4> kPaperPath{Vector2d(0, 6), Vector2d(0, 12), Vector2d(30, 12),
                                         Vector2d(30, 6)};
const std::array<Vector2d, 3> kSlots{Vector2d(8.660254, 0), Vector2d(0, 5), Vector2d(0, -5)};
const Vector2d kObstacle(15, 9);
constexpr double kObstacleRadius = 0.25;

Detour HandMade() {
  Detour d;
  d.active = true;
  d.s_begin = 10;
  d.s_full = 16;
  d.s_release = 20;
  d.s_end = 26;
  d.shift = 3.0;
  return d;
}

double O(const Detour& d, double s) {
  double o, d1, d2;
  d.Offset(s, o, d1, d2);
  return o;
}
double D1(const Detour& d, double s) {
  double o, d1, d2;
  d.Offset(s, o, d1, d2);
  return d1;
}
double D2(const Detour& d, double s) {
  double o, d1, d2;
  d.Offset(s, o, d1, d2);
  return d2;
}

TEST_CASE("Detour offset profile: zero, ramps, plateau", "[detour]") {
  const Detour d = HandMade();
  for (double s : {-5.0, 0.0, 9.99, 10.0, 26.0, 30.0}) {
    INFO("s " << s);
    CHECK(O(d, s) == 0.0);
    CHECK(D1(d, s) == 0.0);
    CHECK(D2(d, s) == 0.0);
  }
  for (double s : {16.0, 17.5, 20.0}) {
    CHECK(O(d, s) == 3.0);
    CHECK(D1(d, s) == 0.0);
  }
  // Ramp midpoints: o = h/2, steepest slope 1.5·h/L.
  CHECK(O(d, 13.0) == Approx(1.5));
  CHECK(D1(d, 13.0) == Approx(1.5 * 3.0 / 6.0));
  CHECK(D2(d, 13.0) == Approx(0.0).margin(1e-15));
  CHECK(O(d, 23.0) == Approx(1.5));
  CHECK(D1(d, 23.0) == Approx(-1.5 * 3.0 / 6.0));
  // o = h(3u² − 2u³) at u = 1/4.
  CHECK(O(d, 11.5) == Approx(3.0 * (3.0 / 16 - 2.0 / 64)));
  // Monotone ramps, within [0, h].
  for (double s = 10.0; s < 26.0; s += 0.01) {
    REQUIRE(O(d, s) >= 0.0);
    REQUIRE(O(d, s) <= 3.0);
    REQUIRE((s < 16.0 ? D1(d, s) >= 0.0 : D1(d, s) <= 0.0));
  }
  // Inactive: zero everywhere.
  Detour off = d;
  off.active = false;
  CHECK(O(off, 18.0) == 0.0);
  // A negative shift mirrors to port.
  Detour port = d;
  port.shift = -3.0;
  CHECK(O(port, 13.0) == Approx(-1.5));
  CHECK(O(port, 18.0) == -3.0);
}

TEST_CASE("Detour offset is C1 at the four knots", "[detour]") {
  const Detour d = HandMade();
  const double h = 1e-7;
  for (double knot : {d.s_begin, d.s_full, d.s_release, d.s_end}) {
    INFO("knot " << knot);
    CHECK(O(d, knot - h) == Approx(O(d, knot + h)).margin(1e-9));
    CHECK(D1(d, knot - h) == Approx(D1(d, knot + h)).margin(1e-6));
    CHECK(D1(d, knot - h) == Approx(0.0).margin(1e-6));
  }
}

TEST_CASE("Detour offset derivatives match finite differences", "[detour]") {
  const Detour d = HandMade();
  const double h = 1e-5;
  for (double s : {10.3, 12.0, 14.9, 15.9, 20.2, 22.0, 25.5}) {
    INFO("s " << s);
    CHECK((O(d, s + h) - O(d, s - h)) / (2 * h) == Approx(D1(d, s)).margin(1e-8));
    CHECK((D1(d, s + h) - D1(d, s - h)) / (2 * h) == Approx(D2(d, s)).margin(1e-6));
  }
}

TEST_CASE("PlanDetour clears the paper's obstacle at (15, 9)", "[detour][paper]") {
  const ObstacleAvoidanceParams p;  // clearance 3.3, ramp 6
  REQUIRE(p.clearance == 3.3);
  REQUIRE(p.ramp_length == 6.0);
  for (double radius : {0.0, 2.0}) {
    INFO("corner radius " << radius);
    const ReferencePath path(kPaperPath, 0.2, radius);
    const Detour d = PlanDetour(path, 0.0, kSlots, kObstacle, kObstacleRadius, p);
    REQUIRE(d.active);
    CHECK(d.obstacle == kObstacle);
    CHECK(d.s_begin >= 0.0);
    CHECK(d.s_begin < d.s_full);
    CHECK(d.s_full <= d.s_release);
    CHECK(d.s_release < d.s_end);
    CHECK(d.s_end <= path.length());
    CHECK(d.s_full - d.s_begin <= p.ramp_length + 1e-12);
    CHECK(d.s_end - d.s_release <= p.ramp_length + 1e-12);
    // The obstacle lies inside the triangle: the formation moves about 5 m aside.
    CHECK(std::abs(d.shift) > 3.0);
    CHECK(std::abs(d.shift) < 7.0);
    // The ramps start and end on the nominal path.
    CHECK(O(d, d.s_begin) == 0.0);
    CHECK(O(d, d.s_end) == 0.0);
    CHECK(O(d, 0.5 * (d.s_begin + d.s_full)) == Approx(0.5 * d.shift));
    const ReferenceState at_begin = path.At(d.s_begin / 0.2);
    CHECK((ApplyDetour(at_begin, d).p_n - at_begin.p_n).norm() < 1e-9);
    // Every slot keeps radius + clearance over the whole path; the nominal path does not.
    const double need = kObstacleRadius + p.clearance;
    CHECK(MinSlotDistance(path, d, 0.0, path.length(), kSlots, kObstacle) >= need - 1e-6);
    const double nominal = MinSlotDistance(path, Detour{}, 0.0, path.length(), kSlots, kObstacle);
    CHECK(nominal < 2.5);
    CHECK(nominal == Approx(2.0).margin(0.01));  // slot (0, −5) passes (15, 7)
  }
}

TEST_CASE("PlanDetour: no detour when the path is clear", "[detour]") {
  const ObstacleAvoidanceParams p;
  const ReferencePath path(kPaperPath, 0.2, 2.0);
  CHECK_FALSE(PlanDetour(path, 0.0, kSlots, Vector2d(15, 40), kObstacleRadius, p).active);
  // Already past the obstacle: nothing left to avoid.
  CHECK_FALSE(PlanDetour(path, 35.0, kSlots, kObstacle, kObstacleRadius, p).active);
}

TEST_CASE("ApplyDetour with an inactive detour returns the input unchanged", "[detour]") {
  const ReferencePath path(kPaperPath, 0.2, 2.0);
  for (double t : {0.0, 30.0, 90.0, 500.0}) {
    const ReferenceState nom = path.At(t);
    const ReferenceState m = ApplyDetour(nom, Detour{});
    CHECK(m.p_n == nom.p_n);
    CHECK(m.psi == nom.psi);
    CHECK(m.v_n == nom.v_n);
    CHECK(m.r == nom.r);
    CHECK(m.s == nom.s);
  }
}

TEST_CASE("ApplyDetour on the plateau of a straight segment shifts to starboard", "[detour]") {
  const ReferencePath path(kPaperPath, 0.2, 0.0);
  const ObstacleAvoidanceParams p;
  const Detour d = PlanDetour(path, 0.0, kSlots, kObstacle, kObstacleRadius, p);
  REQUIRE(d.active);
  const double s = 0.5 * (d.s_full + d.s_release);
  REQUIRE(s > 6.0);  // on the northbound leg (0, 12) → (30, 12)
  REQUIRE(s < 36.0);
  const ReferenceState nom = path.At(s / 0.2);
  const ReferenceState m = ApplyDetour(nom, d);
  REQUIRE(nom.psi == Approx(0.0).margin(1e-12));
  // Starboard of a northbound path is east.
  const Vector2d starboard(-std::sin(nom.psi), std::cos(nom.psi));
  CHECK((m.p_n - (nom.p_n + d.shift * starboard)).norm() < 1e-12);
  CHECK(m.p_n.y() == Approx(12.0 + d.shift));
  CHECK(m.psi == Approx(nom.psi).margin(1e-15));
  CHECK((m.v_n - nom.v_n).norm() < 1e-15);
  CHECK(m.r == Approx(0.0).margin(1e-15));
  CHECK(m.s == nom.s);
}

TEST_CASE("ApplyDetour: velocity and heading rate are the derivatives of the detoured path",
          "[detour]") {
  // The paper plan on the rounded path: the ramp out crosses the first corner arc.
  const double speed = 0.2;
  const ReferencePath path(kPaperPath, speed, 2.0);
  const Detour d =
      PlanDetour(path, 0.0, kSlots, kObstacle, kObstacleRadius, ObstacleAvoidanceParams{});
  REQUIRE(d.active);
  REQUIRE(d.s_begin < 4.0 + kPi);  // the ramp overlaps the arc [4, 4 + π]
  const double h = 1e-4;
  int on_ramp = 0;
  for (double t = 0.123; t < path.length() / speed - 1.0; t += 0.5) {
    const ReferenceState m = ApplyDetour(path.At(t), d);
    const ReferenceState a = ApplyDetour(path.At(t - h), d);
    const ReferenceState b = ApplyDetour(path.At(t + h), d);
    INFO("t " << t << " s " << m.s);
    const Vector2d v_fd = (b.p_n - a.p_n) / (2 * h);
    REQUIRE((v_fd - m.v_n).norm() < 1e-6);
    REQUIRE(WrapAngle(std::atan2(m.v_n.y(), m.v_n.x()) - m.psi) == Approx(0.0).margin(1e-12));
    REQUIRE(WrapAngle(b.psi - a.psi) / (2 * h) == Approx(m.r).margin(1e-6));
    double o, d1, d2;
    d.Offset(m.s, o, d1, d2);
    if (d1 != 0.0) ++on_ramp;
  }
  CHECK(on_ramp > 20);
}

}  // namespace
}  // namespace shoal
