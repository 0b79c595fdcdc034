// SPDX-License-Identifier: Apache-2.0
// Tests of the per-drone obstacle repulsion (common/control/obstacle_repulsion.hpp):
// support and direction of the force, the barrier at the clearance ring, the
// braking on the speed of approach, and in closed loop (DANNC law on the
// 3-DOF model) that a drone pulled straight through an obstacle, fixed or
// moving, never comes closer than the clearance.

#include "control/obstacle_repulsion.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "control/dannc_controller.hpp"
#include "model/vehicle_model.hpp"

namespace shoal {
namespace {

ObstacleRepulsionParams Enabled() {
  ObstacleRepulsionParams p;
  p.enabled = true;
  return p;  // clearance 1, band 3, gain 20, damping 40
}

ObstacleObservation At(double x, double y, double radius = 0.5,
                       Vector2d v_io_b = Vector2d::Zero()) {
  ObstacleObservation o;
  o.p_io_b = Vector2d(x, y);
  o.radius = radius;
  o.v_io_b = v_io_b;
  return o;
}

Vector3d Force(const std::vector<ObstacleObservation>& c, const ObstacleRepulsionParams& p) {
  return ObstacleRepulsionForce(c, p);
}

TEST_CASE("Obstacle repulsion acts only inside the band, away from the obstacle",
          "[obstacle_repulsion]") {
  const ObstacleRepulsionParams p = Enabled();
  // Surface 4.5 m away: beyond clearance + band = 4 m.
  CHECK(Force({At(5.0, 0.0)}, p).isZero(0.0));
  // Exactly at the band's edge: zero, and continuous just inside.
  CHECK(Force({At(4.5, 0.0)}, p).isZero(0.0));
  CHECK(Force({At(4.5 - 1e-9, 0.0)}, p).norm() < 1e-6);
  // Middle of the band (rho = 1.5): gain·(3/1.5 − 1) = gain, pointing away.
  const Vector3d mid = Force({At(0.0, 3.0)}, p);
  CHECK(mid.x() == Approx(0.0).margin(1e-12));
  CHECK(mid.y() == Approx(-20.0).epsilon(1e-12));
  CHECK(mid.z() == 0.0);
  // Disabled: nothing.
  ObstacleRepulsionParams off = p;
  off.enabled = false;
  CHECK(Force({At(0.0, 1.6)}, off).isZero(0.0));
}

TEST_CASE("Obstacle repulsion is a barrier at the clearance ring", "[obstacle_repulsion]") {
  const ObstacleRepulsionParams p = Enabled();
  double previous = 0.0;
  for (double rho = 2.9; rho > 1e-3; rho *= 0.8) {
    const double f = Force({At(rho + 1.5, 0.0)}, p).norm();
    INFO("rho " << rho);
    CHECK(f > previous);  // grows monotonically towards the ring
    CHECK(f == Approx(20.0 * (3.0 / rho - 1.0)).epsilon(1e-12));
    previous = f;
  }
  CHECK(previous > 1e4);  // far beyond any thruster near the ring
  // Inside the ring: the largest push, still away.
  const Vector3d inside = Force({At(-1.2, 0.0)}, p);
  CHECK(inside.x() == Approx(2e4));
}

TEST_CASE("Obstacle repulsion brakes on the speed of approach only", "[obstacle_repulsion]") {
  const ObstacleRepulsionParams p = Enabled();
  // rho = 1.5: static part 20 N; approaching at 0.5 m/s adds 40·0.5·(1 − 0.5) = 10 N.
  const Vector3d closing = Force({At(3.0, 0.0, 0.5, Vector2d(-0.5, 0.0))}, p);
  CHECK(closing.x() == Approx(-30.0).epsilon(1e-12));
  const Vector3d opening = Force({At(3.0, 0.0, 0.5, Vector2d(0.5, 0.0))}, p);
  CHECK(opening.x() == Approx(-20.0).epsilon(1e-12));
  // Sliding past (velocity across the line of sight) adds nothing.
  const Vector3d sliding = Force({At(3.0, 0.0, 0.5, Vector2d(0.0, 0.4))}, p);
  CHECK(sliding.x() == Approx(-20.0).epsilon(1e-12));
}

TEST_CASE("Obstacle repulsion sums contacts and skips degenerate ones", "[obstacle_repulsion]") {
  const ObstacleRepulsionParams p = Enabled();
  // Two obstacles symmetric about the bow: the lateral pushes cancel.
  const Vector3d f = Force({At(2.0, 2.0), At(2.0, -2.0)}, p);
  CHECK(f.y() == Approx(0.0).margin(1e-12));
  CHECK(f.x() < 0.0);
  // A contact at the drone's own position has no direction: ignored.
  CHECK(Force({At(0.0, 0.0)}, p).isZero(0.0));
  ObstacleObservation bad = At(2.0, 0.0);
  bad.v_io_b.x() = std::nan("");
  CHECK(Force({bad}, p).isZero(0.0));
}

/// A drone pulled by the DANNC law towards a reference point 30 m ahead with
/// an obstacle of radius 1 m on the straight line; the obstacle either fixed
/// or crossing the line. Returns the smallest distance to the obstacle's
/// surface over `seconds`, and where the drone ended.
struct Pass {
  double min_surface = 1e300;
  Vector2d end = Vector2d::Zero();
};

Pass PullThrough(bool repulsion, const Vector2d& obstacle_velocity, double seconds) {
  VehicleParams vp;
  vp.unmodelled_dynamics = true;
  vp.disturbance = true;
  const VehicleModel model(vp);
  ObstacleRepulsionParams orp = Enabled();
  orp.enabled = repulsion;
  DanncController ctrl(ControllerParams{}, CollisionAvoidanceParams{}, vp.mass_diag, orp);
  VehicleState s;
  const Vector2d goal(30.0, 0.0);
  const Vector2d obstacle0(12.0, 0.0 - 10.0 * obstacle_velocity.y());
  const double radius = 1.0;
  Pass out;
  const double dt = 0.01, h = 0.001;
  for (int k = 0; k * dt < seconds; ++k) {
    const double t = k * dt;
    const Vector2d ob = obstacle0 + t * obstacle_velocity;
    const Matrix2d rt = Rot2(s.eta[2]).transpose();
    const Vector2d v_n = Rot2(s.eta[2]) * s.nu.head<2>();
    std::array<ObstacleObservation, 1> contact{};
    contact[0].p_io_b = rt * (ob - s.eta.head<2>());
    contact[0].radius = radius;
    contact[0].v_io_b = rt * (obstacle_velocity - v_n);
    std::array<ConsensusLink, 1> link{};
    link[0].rel.p_n = goal - s.eta.head<2>();
    link[0].rel.psi = WrapAngle(0.0 - s.eta[2]);
    link[0].rel.v_n = -v_n;
    link[0].rel.r = -s.nu[2];
    ControllerInput in;
    in.t_s = t;
    in.psi = s.eta[2];
    in.nu = s.nu;
    in.links = link;
    in.obstacles = contact;
    ControlTerms terms;
    REQUIRE(ctrl.Step(in, dt, terms) == StepStatus::kOk);
    const Vector3d tau = model.Saturate(terms.tau);
    for (int j = 0; j < 10; ++j) s = model.Step(t + j * h, s, tau, h);
    out.min_surface = std::min(out.min_surface, (s.eta.head<2>() - ob).norm() - radius);
  }
  out.end = s.eta.head<2>();
  return out;
}

TEST_CASE("A drone pulled through an obstacle keeps the clearance (closed loop)",
          "[obstacle_repulsion][closed_loop]") {
  // Without repulsion the drone drives straight through the obstacle.
  const Pass blind = PullThrough(false, Vector2d::Zero(), 120.0);
  CHECK(blind.min_surface < 0.0);
  // With it, it stops short or slides round, never inside the 1 m clearance.
  const Pass fixed = PullThrough(true, Vector2d::Zero(), 120.0);
  INFO("fixed obstacle: closest surface " << fixed.min_surface << " m");
  CHECK(fixed.min_surface >= 1.0);
  // A moving obstacle crossing the line at 0.3 m/s: kept clear too.
  const Pass moving = PullThrough(true, Vector2d(0.0, 0.3), 120.0);
  INFO("moving obstacle: closest surface " << moving.min_surface << " m");
  CHECK(moving.min_surface >= 1.0);
  // Once the moving obstacle has gone by, the drone reaches its goal.
  CHECK((moving.end - Vector2d(30.0, 0.0)).norm() < 1.0);
}

}  // namespace
}  // namespace shoal
