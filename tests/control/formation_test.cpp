// SPDX-License-Identifier: Apache-2.0
// Tests of the time-varying formation (common/control/formation.hpp, eq.
// 29–30): the paper's triangle, passage capping to h − Δ, and the
// rate-limited scale.

#include "control/formation.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

namespace shoal {
namespace {

// The paper's offsets: a triangle of side 10 m.
const std::array<Vector2d, 3> kTriangle{Vector2d(8.660254, 0), Vector2d(0, 5), Vector2d(0, -5)};

TEST_CASE("MaxPairwiseDistance of the paper's triangle is 10 m", "[formation]") {
  CHECK(MaxPairwiseDistance(kTriangle) == Approx(10.0).epsilon(1e-7));
  const std::vector<Vector2d> one{Vector2d(1, 2)};
  CHECK(MaxPairwiseDistance(one) == 0.0);
  CHECK(MaxPairwiseDistance(std::span<const Vector2d>()) == 0.0);
  const std::vector<Vector2d> line{Vector2d(0, 0), Vector2d(3, 4), Vector2d(-3, -4)};
  CHECK(MaxPairwiseDistance(line) == Approx(10.0));
}

TEST_CASE("PassageScale caps every pair at h - delta (eq. 30)", "[formation][eq30]") {
  const double scale = PassageScale(kTriangle, 8.0, 2.0);
  CHECK(scale == Approx(0.6).epsilon(1e-7));
  for (size_t i = 0; i < kTriangle.size(); ++i) {
    for (size_t j = i + 1; j < kTriangle.size(); ++j) {
      CHECK(scale * (kTriangle[i] - kTriangle[j]).norm() <= 6.0 + 1e-12);
    }
  }
  // Fits already: no shrinking, never growing past nominal.
  CHECK(PassageScale(kTriangle, 14.0, 2.0) == 1.0);
  CHECK(PassageScale(kTriangle, 12.0, 2.0) == Approx(1.0));
  // Degenerate input returns 1 (documented).
  CHECK(PassageScale(kTriangle, 2.0, 2.0) == 1.0);
  CHECK(PassageScale(kTriangle, 1.0, 2.0) == 1.0);
  CHECK(PassageScale(kTriangle, std::numeric_limits<double>::quiet_NaN(), 2.0) == 1.0);
  CHECK(PassageScale(kTriangle, std::numeric_limits<double>::infinity(), 2.0) == 1.0);
  const std::vector<Vector2d> one{Vector2d(1, 2)};
  CHECK(PassageScale(one, 8.0, 2.0) == 1.0);
}

TEST_CASE("FormationScale follows its target at the rate limit", "[formation][eq29]") {
  FormationScale s(0.05);
  CHECK(s.value() == 1.0);
  CHECK(s.target() == 1.0);
  s.set_target(0.6);
  const double dt = 0.01;
  double prev = s.value();
  for (int k = 0; k < 1000; ++k) {
    s.Update(dt);
    REQUIRE(prev - s.value() <= 0.05 * dt + 1e-15);  // rate limit
    REQUIRE(s.value() >= 0.6);                       // never overshoots
    prev = s.value();
    if (k == 399) CHECK(s.value() == Approx(0.8).epsilon(1e-12));  // 400 steps × 5e-4
  }
  CHECK(s.value() == Approx(0.6).margin(1e-12));
  // Back up to 1 at the same rate.
  s.set_target(1.0);
  s.Update(dt);
  CHECK(s.value() == Approx(0.6 + 5e-4).epsilon(1e-12));
  for (int k = 0; k < 2000; ++k) {
    s.Update(dt);
    REQUIRE(s.value() <= 1.0);
  }
  CHECK(s.value() == Approx(1.0).margin(1e-12));
  // A big step lands exactly on the target.
  FormationScale fast(0.05);
  fast.set_target(0.99);
  fast.Update(10.0);
  CHECK(fast.value() == 0.99);
}

TEST_CASE("FormationScale target is clamped to 0 < target <= 1", "[formation]") {
  FormationScale s(0.05);
  s.set_target(2.0);
  CHECK(s.target() == 1.0);
  s.set_target(0.0);
  CHECK(s.target() == 1e-3);
  s.set_target(-5.0);
  CHECK(s.target() == 1e-3);
}

}  // namespace
}  // namespace shoal
