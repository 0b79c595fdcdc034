// SPDX-License-Identifier: Apache-2.0
// Tests of the control parameter structs (common/control/params.hpp): the
// defaults validate, and each bad value throws std::invalid_argument naming
// the field and the value.

#include "control/params.hpp"

#include <catch2/catch.hpp>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace shoal {
namespace {

using Catch::Matchers::Contains;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename P>
std::string ErrorOf(const P& p) {
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("Default parameters validate", "[params]") {
  CHECK_NOTHROW(ControllerParams{}.Validate());
  CHECK_NOTHROW(CollisionAvoidanceParams{}.Validate());
  CHECK_NOTHROW(ObstacleAvoidanceParams{}.Validate());
  CHECK_NOTHROW(FormationParams{}.Validate());
  // The paper's values where it gives them.
  const ControllerParams c;
  CHECK(c.q_diag == Vector6d::Ones());
  CHECK(c.basis.neurons == 10);
  CHECK(c.basis.kappa == 2.0);
  const CollisionAvoidanceParams ca;
  CHECK(ca.d_in == 4.0);
  CHECK(ca.d_out == 7.0);
  CHECK(ca.sigma == 3.0);
}

TEST_CASE("ControllerParams::Validate names the bad field", "[params][bad-input]") {
  struct Case {
    std::function<void(ControllerParams&)> mutate;
    const char* field;
  };
  const std::vector<Case> cases{
      {[](ControllerParams& p) { p.q_diag[2] = 0.0; }, "controller.q_diag"},
      {[](ControllerParams& p) { p.basis.neurons = 0; }, "controller.neurons"},
      {[](ControllerParams& p) { p.basis.neurons = kMaxNeurons + 1; }, "controller.neurons"},
      {[](ControllerParams& p) { p.basis.width = -1.0; }, "controller.width"},
      {[](ControllerParams& p) { p.basis.kappa = kNaN; }, "controller.kappa"},
      {[](ControllerParams& p) { p.basis.input_scale[4] = 0.0; }, "controller.input_scale"},
      {[](ControllerParams& p) { p.gamma_c = -0.1; }, "controller.gamma_c"},
      {[](ControllerParams& p) { p.c_min = 0.0; }, "controller.c_min"},
      {[](ControllerParams& p) { p.c_max = 0.5; }, "controller.c_max"},
      {[](ControllerParams& p) { p.c0 = 3.0; }, "controller.c0"},
      {[](ControllerParams& p) { p.gamma_w = kNaN; }, "controller.gamma_w"},
      {[](ControllerParams& p) { p.w_bound[1] = 0.0; }, "controller.w_bound"},
      {[](ControllerParams& p) { p.w_epsilon = 0.0; }, "controller.w_epsilon"},
      {[](ControllerParams& p) { p.w_epsilon = 1.5; }, "controller.w_epsilon"},
      {[](ControllerParams& p) { p.gamma_s = -1.0; }, "controller.gamma_s"},
      {[](ControllerParams& p) { p.s_max = kNaN; }, "controller.s_max"},
      {[](ControllerParams& p) { p.robust_floor = 0.0; }, "controller.robust_floor"},
  };
  for (const Case& c : cases) {
    ControllerParams p;
    c.mutate(p);
    INFO(c.field);
    CHECK_THROWS_AS(p.Validate(), std::invalid_argument);
    CHECK_THAT(ErrorOf(p), Contains(c.field));
  }
  // The message carries the value.
  ControllerParams p;
  p.c0 = 3.5;
  CHECK_THAT(ErrorOf(p), Contains("3.5"));
}

TEST_CASE("Avoidance and formation parameters name the bad field", "[params][bad-input]") {
  CollisionAvoidanceParams ca;
  ca.d_out = 4.0;  // not above d_in
  CHECK_THAT(ErrorOf(ca), Contains("collision_avoidance.d_out") && Contains("4"));
  ca = CollisionAvoidanceParams{};
  ca.d_in = 0.0;
  CHECK_THAT(ErrorOf(ca), Contains("collision_avoidance.d_in"));
  ca = CollisionAvoidanceParams{};
  ca.sigma = kNaN;
  CHECK_THAT(ErrorOf(ca), Contains("collision_avoidance.sigma"));
  ca = CollisionAvoidanceParams{};
  ca.gain = -1.0;
  CHECK_THAT(ErrorOf(ca), Contains("collision_avoidance.gain"));

  ObstacleAvoidanceParams oa;
  oa.r_in = 0.0;
  CHECK_THAT(ErrorOf(oa), Contains("obstacle_avoidance.r_in"));
  oa = ObstacleAvoidanceParams{};
  oa.clearance = -0.5;
  CHECK_THAT(ErrorOf(oa), Contains("obstacle_avoidance.clearance"));
  oa = ObstacleAvoidanceParams{};
  oa.ramp_length = kNaN;
  CHECK_THAT(ErrorOf(oa), Contains("obstacle_avoidance.ramp_length"));

  FormationParams f;
  f.scale_rate = 0.0;
  CHECK_THAT(ErrorOf(f), Contains("formation.scale_rate"));
  f = FormationParams{};
  f.passage_lookahead = -1.0;
  CHECK_THAT(ErrorOf(f), Contains("formation.passage_lookahead"));
  f = FormationParams{};
  f.passage_exit_margin = kNaN;
  CHECK_THAT(ErrorOf(f), Contains("formation.passage_exit_margin"));
}

}  // namespace
}  // namespace shoal
