// SPDX-License-Identifier: Apache-2.0
// Tests of the formation shapes and slot assignment (common/control/shapes.hpp)
// and of the scheduled time-varying formation and its passage fit
// (common/control/formation.hpp, eq. 29–30): exact slot positions, the
// spacing invariant, passage fitting, the Hungarian assignment against brute
// force and the CAPT separation bound, the quintic blend and
// FormationSchedule.

#include "control/shapes.hpp"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "control/formation.hpp"

namespace shoal {
namespace {

constexpr double kS = 8.0;  // spacing (m) of most cases
const double kR2 = std::numbers::sqrt2 / 2.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<ShapeKind, 6> kAllKinds{ShapeKind::kLineAbreast, ShapeKind::kColumn,
                                             ShapeKind::kWedge,       ShapeKind::kDiamond,
                                             ShapeKind::kCircle,      ShapeKind::kGrid};

ShapeSpec Spec(ShapeKind kind, double spacing = kS, double heading = 0.0) {
  ShapeSpec s;
  s.kind = kind;
  s.spacing_m = spacing;
  s.heading_rad = heading;
  return s;
}

void CheckSlots(const std::vector<Vector2d>& got, const std::vector<Vector2d>& want) {
  REQUIRE(got.size() == want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    INFO("slot " << k << " got " << got[k].transpose() << " want " << want[k].transpose());
    CHECK((got[k] - want[k]).norm() < 1e-12);
  }
}

double MinPairwiseDistance(std::span<const Vector2d> p) {
  double m = kInf;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j) m = std::min(m, (p[i] - p[j]).norm());
  return m;
}

// Uniform in [lo, hi) from the raw mt19937 output (portable across standard
// libraries, unlike std::uniform_real_distribution).
double Uniform(std::mt19937& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

std::vector<Vector2d> RandomPoints(std::mt19937& rng, int n, double half_width) {
  std::vector<Vector2d> p;
  for (int k = 0; k < n; ++k)
    p.emplace_back(Uniform(rng, -half_width, half_width), Uniform(rng, -half_width, half_width));
  return p;
}

double AssignmentCost(std::span<const Vector2d> from, std::span<const Vector2d> to,
                      const std::vector<int>& slot_of) {
  double c = 0.0;
  for (size_t k = 0; k < from.size(); ++k)
    c += (from[k] - to[static_cast<size_t>(slot_of[k])]).squaredNorm();
  return c;
}

bool IsPermutation(const std::vector<int>& p) {
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 0; k < sorted.size(); ++k)
    if (sorted[k] != static_cast<int>(k)) return false;
  return true;
}

/// Minimum distance between any two vehicles moving synchronously on
/// straight lines from[k] → to[slot_of[k]], sampled at `samples` values of τ
/// in [0, 1] (ends included).
double MinBlendDistance(std::span<const Vector2d> from, std::span<const Vector2d> to,
                        const std::vector<int>& slot_of, int samples) {
  double m = kInf;
  std::vector<Vector2d> p(from.size());
  for (int i = 0; i < samples; ++i) {
    const double tau = static_cast<double>(i) / (samples - 1);
    for (size_t k = 0; k < from.size(); ++k)
      p[k] = (1.0 - tau) * from[k] + tau * to[static_cast<size_t>(slot_of[k])];
    m = std::min(m, MinPairwiseDistance(p));
  }
  return m;
}

/// The same minimum, exact: per pair, d(τ) = a + τ·(b − a) with a, b the
/// start and goal differences; ‖d‖² is minimised at τ* = clamp(−a·c/‖c‖²).
double ExactMinBlendDistance(std::span<const Vector2d> from, std::span<const Vector2d> to,
                             const std::vector<int>& slot_of) {
  double m = kInf;
  for (size_t i = 0; i < from.size(); ++i) {
    for (size_t j = i + 1; j < from.size(); ++j) {
      const Vector2d a = from[i] - from[j];
      const Vector2d b = to[static_cast<size_t>(slot_of[i])] - to[static_cast<size_t>(slot_of[j])];
      const Vector2d c = b - a;
      const double cc = c.squaredNorm();
      const double tau = cc > 0.0 ? std::clamp(-a.dot(c) / cc, 0.0, 1.0) : 0.0;
      m = std::min(m, (a + tau * c).norm());
    }
  }
  return m;
}

// ---------------------------------------------------------------- names

TEST_CASE("ParseShapeKind and ShapeName round-trip, 'v' is the wedge", "[shapes]") {
  for (ShapeKind kind : kAllKinds) CHECK(ParseShapeKind(ShapeName(kind)) == kind);
  CHECK(ParseShapeKind("line_abreast") == ShapeKind::kLineAbreast);
  CHECK(ParseShapeKind("column") == ShapeKind::kColumn);
  CHECK(ParseShapeKind("wedge") == ShapeKind::kWedge);
  CHECK(ParseShapeKind("v") == ShapeKind::kWedge);
  CHECK(ParseShapeKind("diamond") == ShapeKind::kDiamond);
  CHECK(ParseShapeKind("circle") == ShapeKind::kCircle);
  CHECK(ParseShapeKind("grid") == ShapeKind::kGrid);
  CHECK(std::string(ShapeName(ShapeKind::kWedge)) == "wedge");
  CHECK(std::string(ShapeName(static_cast<ShapeKind>(42))) == "unknown");
}

TEST_CASE("ParseShapeKind rejects other text, naming it and the valid names", "[shapes]") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_AS(ParseShapeKind("echelon"), std::invalid_argument);
  CHECK_THROWS_WITH(ParseShapeKind("echelon"), Contains("'echelon'") && Contains("line_abreast") &&
                                                   Contains("column") && Contains("wedge") &&
                                                   Contains("v,") && Contains("diamond") &&
                                                   Contains("circle") && Contains("grid"));
  CHECK_THROWS_WITH(ParseShapeKind(""), Contains("''"));
  CHECK_THROWS_AS(ParseShapeKind("Wedge"), std::invalid_argument);  // exact, lower case
  CHECK_THROWS_AS(ParseShapeKind("V"), std::invalid_argument);
}

// ------------------------------------------------------------- validate

TEST_CASE("ShapeSpec::Validate names the field and the value", "[shapes]") {
  using Catch::Matchers::Contains;
  CHECK_NOTHROW(ShapeSpec{}.Validate());
  ShapeSpec s;
  s.spacing_m = -1.5;
  CHECK_THROWS_WITH(s.Validate(), Contains("spacing_m") && Contains("-1.5"));
  s.spacing_m = 0.0;
  CHECK_THROWS_WITH(s.Validate(), Contains("spacing_m") && Contains("= 0"));
  s.spacing_m = kNaN;
  CHECK_THROWS_WITH(s.Validate(), Contains("spacing_m") && Contains("nan"));
  s = ShapeSpec{};
  s.wedge_angle_deg = 180.0;
  CHECK_THROWS_WITH(s.Validate(), Contains("wedge_angle_deg") && Contains("180"));
  s.wedge_angle_deg = 0.0;
  CHECK_THROWS_WITH(s.Validate(), Contains("wedge_angle_deg") && Contains("(0, 180)"));
  s.wedge_angle_deg = kInf;
  CHECK_THROWS_WITH(s.Validate(), Contains("wedge_angle_deg") && Contains("inf"));
  s.wedge_angle_deg = 179.9;
  CHECK_NOTHROW(s.Validate());
  s = ShapeSpec{};
  s.columns = -3;
  CHECK_THROWS_WITH(s.Validate(), Contains("columns") && Contains("-3"));
  s = ShapeSpec{};
  s.heading_rad = kNaN;
  CHECK_THROWS_WITH(s.Validate(), Contains("heading_rad") && Contains("nan"));
  s = ShapeSpec{};
  s.kind = static_cast<ShapeKind>(9);
  CHECK_THROWS_WITH(s.Validate(), Contains("kind") && Contains("9"));
  // ShapeSlots validates, and wants n >= 1.
  s = ShapeSpec{};
  s.spacing_m = -2.0;
  CHECK_THROWS_WITH(ShapeSlots(s, 3), Contains("spacing_m") && Contains("-2"));
  CHECK_THROWS_WITH(ShapeSlots(ShapeSpec{}, 0), Contains("'n' = 0"));
  CHECK_THROWS_AS(ShapeSlots(ShapeSpec{}, -4), std::invalid_argument);
}

// ------------------------------------------------------- exact positions

TEST_CASE("Line abreast: centred on the origin, centre-out, starboard first", "[shapes]") {
  const ShapeSpec s = Spec(ShapeKind::kLineAbreast);
  CheckSlots(ShapeSlots(s, 1), {Vector2d(0, 0)});
  CheckSlots(ShapeSlots(s, 2), {Vector2d(0, 4), Vector2d(0, -4)});
  CheckSlots(ShapeSlots(s, 3), {Vector2d(0, 0), Vector2d(0, 8), Vector2d(0, -8)});
  CheckSlots(ShapeSlots(s, 4),
             {Vector2d(0, 4), Vector2d(0, -4), Vector2d(0, 12), Vector2d(0, -12)});
  CheckSlots(ShapeSlots(s, 5),
             {Vector2d(0, 0), Vector2d(0, 8), Vector2d(0, -8), Vector2d(0, 16), Vector2d(0, -16)});
  for (int n = 1; n <= 12; ++n) {  // centred: the offsets sum to zero
    const auto slots = ShapeSlots(s, n);
    Vector2d sum = Vector2d::Zero();
    for (const auto& d : slots) sum += d;
    CHECK(sum.norm() < 1e-12);
  }
}

TEST_CASE("Column: one behind the other along -heading", "[shapes]") {
  CheckSlots(ShapeSlots(Spec(ShapeKind::kColumn), 3),
             {Vector2d(0, 0), Vector2d(-8, 0), Vector2d(-16, 0)});
  CheckSlots(ShapeSlots(Spec(ShapeKind::kColumn, 2.5), 2), {Vector2d(0, 0), Vector2d(-2.5, 0)});
}

TEST_CASE("Wedge: apex at the origin, arms at +-half the opening", "[shapes]") {
  const double c = kS * std::cos(std::numbers::pi / 4), sn = kS * std::sin(std::numbers::pi / 4);
  CheckSlots(ShapeSlots(Spec(ShapeKind::kWedge), 3),
             {Vector2d(0, 0), Vector2d(-c, sn), Vector2d(-c, -sn)});
  CheckSlots(ShapeSlots(Spec(ShapeKind::kWedge), 5),
             {Vector2d(0, 0), Vector2d(-c, sn), Vector2d(-c, -sn), Vector2d(-2 * c, 2 * sn),
              Vector2d(-2 * c, -2 * sn)});
  // A 120° V: arms at ±60° from astern, neighbours on an arm 8 m apart.
  ShapeSpec wide = Spec(ShapeKind::kWedge);
  wide.wedge_angle_deg = 120.0;
  CheckSlots(ShapeSlots(wide, 4), {Vector2d(0, 0), Vector2d(-4, 8 * std::sin(std::numbers::pi / 3)),
                                   Vector2d(-4, -8 * std::sin(std::numbers::pi / 3)),
                                   Vector2d(-8, 16 * std::sin(std::numbers::pi / 3))});
  // At 60° the rank-1 pair is exactly the spacing apart, arm step still 8.
  ShapeSpec sixty = Spec(ShapeKind::kWedge);
  sixty.wedge_angle_deg = 60.0;
  const auto s60 = ShapeSlots(sixty, 3);
  CHECK(s60[1].norm() == Approx(8.0));
  CHECK((s60[1] - s60[2]).norm() == Approx(8.0));
  // Narrower than 60°: the arm step grows to s / (2 sin(α/2)) so the rank-1
  // pair stays 8 m apart.
  ShapeSpec narrow = Spec(ShapeKind::kWedge);
  narrow.wedge_angle_deg = 30.0;
  const auto s30 = ShapeSlots(narrow, 5);
  const double step = 8.0 / (2.0 * std::sin(std::numbers::pi / 12));
  CHECK(s30[1].norm() == Approx(step));
  CHECK((s30[3] - s30[1]).norm() == Approx(step));
  CHECK((s30[1] - s30[2]).norm() == Approx(8.0));
  CHECK(std::atan2(s30[1].y(), -s30[1].x()) == Approx(std::numbers::pi / 12));
  CHECK(MinPairwiseDistance(s30) == Approx(8.0));
  // "v" is the same shape.
  ShapeSpec v = Spec(ParseShapeKind("v"));
  CheckSlots(ShapeSlots(v, 7), ShapeSlots(Spec(ShapeKind::kWedge), 7));
}

TEST_CASE("Diamond: the square lattice rotated 45 degrees, filled by rings", "[shapes]") {
  const double h = kS * kR2;  // 5.657 m
  CheckSlots(ShapeSlots(Spec(ShapeKind::kDiamond), 1), {Vector2d(0, 0)});
  // 4 = front, starboard, port, back.
  const auto d4 = ShapeSlots(Spec(ShapeKind::kDiamond), 4);
  CheckSlots(d4, {Vector2d(0, 0), Vector2d(-h, h), Vector2d(-h, -h), Vector2d(-2 * h, 0)});
  CHECK((d4[3] - d4[0]).norm() == Approx(kS * std::numbers::sqrt2));
  CHECK((d4[1] - d4[2]).norm() == Approx(kS * std::numbers::sqrt2));
  for (int k = 1; k <= 2; ++k) {  // the sides are one spacing from front and back
    CHECK((d4[static_cast<size_t>(k)] - d4[0]).norm() == Approx(kS));
    CHECK((d4[static_cast<size_t>(k)] - d4[3]).norm() == Approx(kS));
  }
  // 9 = ring 2 added: rows of 1-2-3-2-1 slots behind each other.
  const auto d9 = ShapeSlots(Spec(ShapeKind::kDiamond), 9);
  CheckSlots(d9, {Vector2d(0, 0), Vector2d(-h, h), Vector2d(-h, -h), Vector2d(-2 * h, 0),
                  Vector2d(-2 * h, 2 * h), Vector2d(-2 * h, -2 * h), Vector2d(-3 * h, h),
                  Vector2d(-3 * h, -h), Vector2d(-4 * h, 0)});
  std::array<int, 5> row_count{};
  for (const auto& d : d9) ++row_count[static_cast<size_t>(std::lround(-d.x() / h))];
  CHECK(row_count == std::array<int, 5>{1, 2, 3, 2, 1});
  // A partial ring starts at its front: 5 and 6 add the ring-2 side slots.
  CheckSlots(ShapeSlots(Spec(ShapeKind::kDiamond), 6), {d9[0], d9[1], d9[2], d9[3], d9[4], d9[5]});
}

TEST_CASE("Circle: ring behind the origin, chord between neighbours = spacing", "[shapes]") {
  CheckSlots(ShapeSlots(Spec(ShapeKind::kCircle), 1), {Vector2d(0, 0)});
  CheckSlots(ShapeSlots(Spec(ShapeKind::kCircle), 2), {Vector2d(0, 0), Vector2d(-8, 0)});
  // 3: an equilateral triangle of side 8 pointing forward.
  const double r3 = 8.0 / std::sqrt(3.0);
  CheckSlots(ShapeSlots(Spec(ShapeKind::kCircle), 3),
             {Vector2d(0, 0), Vector2d(-1.5 * r3, 4), Vector2d(-1.5 * r3, -4)});
  // 4: a square of side 8 standing on a corner, R = 8/√2.
  const double r4 = 8.0 * kR2;
  CheckSlots(ShapeSlots(Spec(ShapeKind::kCircle), 4),
             {Vector2d(0, 0), Vector2d(-r4, r4), Vector2d(-r4, -r4), Vector2d(-2 * r4, 0)});
  // 6: R = 8; slot 3 (rank 2, starboard) at 120° round the ring.
  const auto c6 = ShapeSlots(Spec(ShapeKind::kCircle), 6);
  CHECK((c6[3] - Vector2d(-8 + 8 * std::cos(2 * std::numbers::pi / 3),
                          8 * std::sin(2 * std::numbers::pi / 3)))
            .norm() < 1e-12);
  CHECK((c6[5] - Vector2d(-16, 0)).norm() < 1e-12);
  for (int n : {5, 12, 40}) {  // all on the ring, neighbours one chord apart
    const auto slots = ShapeSlots(Spec(ShapeKind::kCircle), n);
    const double radius = 8.0 / (2.0 * std::sin(std::numbers::pi / n));
    const Vector2d centre(-radius, 0.0);
    std::vector<double> angle;
    for (const auto& d : slots) {
      CHECK((d - centre).norm() == Approx(radius).epsilon(1e-12));
      angle.push_back(std::atan2(d.y() - centre.y(), d.x() - centre.x()));
    }
    std::sort(angle.begin(), angle.end());
    for (size_t k = 1; k < angle.size(); ++k)
      CHECK(angle[k] - angle[k - 1] == Approx(2 * std::numbers::pi / n).epsilon(1e-9));
    CHECK(MinPairwiseDistance(slots) == Approx(8.0).epsilon(1e-12));
  }
}

TEST_CASE("Grid: rows abreast, rows spacing apart, each row centred across", "[shapes]") {
  // 4: ceil(sqrt 4) = 2 columns.
  CheckSlots(ShapeSlots(Spec(ShapeKind::kGrid), 4),
             {Vector2d(0, 4), Vector2d(0, -4), Vector2d(-8, 4), Vector2d(-8, -4)});
  // 5: 3 columns; the partial last row of 2 is centred too.
  CheckSlots(ShapeSlots(Spec(ShapeKind::kGrid), 5),
             {Vector2d(0, 0), Vector2d(0, 8), Vector2d(0, -8), Vector2d(-8, 4), Vector2d(-8, -4)});
  // Explicit columns.
  ShapeSpec g = Spec(ShapeKind::kGrid);
  g.columns = 3;
  const auto g7 = ShapeSlots(g, 7);
  CheckSlots(g7, {Vector2d(0, 0), Vector2d(0, 8), Vector2d(0, -8), Vector2d(-8, 0), Vector2d(-8, 8),
                  Vector2d(-8, -8), Vector2d(-16, 0)});
  // Grid of >= n columns = line abreast; of 1 column = column.
  g.columns = 10;
  CheckSlots(ShapeSlots(g, 6), ShapeSlots(Spec(ShapeKind::kLineAbreast), 6));
  g.columns = 1;
  CheckSlots(ShapeSlots(g, 6), ShapeSlots(Spec(ShapeKind::kColumn), 6));
  // 30 slots: 6 columns, 5 rows.
  const auto g30 = ShapeSlots(Spec(ShapeKind::kGrid), 30);
  double min_x = 0.0;
  for (const auto& d : g30) min_x = std::min(min_x, d.x());
  CHECK(min_x == Approx(-32.0));
  CHECK(LateralExtent(g30, 0.0) == Approx(40.0));
}

TEST_CASE("Every shape is rotated into NED by its heading", "[shapes]") {
  // Heading east (π/2): the front points east, starboard is south.
  const double c = kS * kR2;
  CheckSlots(ShapeSlots(Spec(ShapeKind::kWedge, kS, std::numbers::pi / 2), 3),
             {Vector2d(0, 0), Vector2d(-c, -c), Vector2d(c, -c)});
  CheckSlots(ShapeSlots(Spec(ShapeKind::kColumn, kS, std::numbers::pi / 2), 3),
             {Vector2d(0, 0), Vector2d(0, -8), Vector2d(0, -16)});
  CheckSlots(ShapeSlots(Spec(ShapeKind::kLineAbreast, kS, std::numbers::pi / 2), 3),
             {Vector2d(0, 0), Vector2d(-8, 0), Vector2d(8, 0)});
  // Heading south (π): a column trails north.
  CheckSlots(ShapeSlots(Spec(ShapeKind::kColumn, kS, std::numbers::pi), 2),
             {Vector2d(0, 0), Vector2d(8, 0)});
  // Any heading: δ = Rot2(ψ_f)·(the heading-0 slots), for every kind.
  for (ShapeKind kind : kAllKinds) {
    for (double psi : {0.3, -2.1, 3.0}) {
      const auto base = ShapeSlots(Spec(kind), 11);
      const auto turned = ShapeSlots(Spec(kind, kS, psi), 11);
      REQUIRE(turned.size() == base.size());
      for (size_t k = 0; k < base.size(); ++k) {
        INFO(ShapeName(kind) << " psi " << psi << " slot " << k);
        CHECK((turned[k] - Rot2(psi) * base[k]).norm() < 1e-12);
      }
    }
  }
}

// --------------------------------------------------------------- invariants

TEST_CASE("Every shape keeps every pair of slots >= spacing apart, n = 1..40", "[shapes]") {
  std::vector<ShapeSpec> specs;
  for (ShapeKind kind : kAllKinds) specs.push_back(Spec(kind));
  for (double angle : {5.0, 20.0, 59.0, 60.0, 61.0, 120.0, 179.0}) {
    ShapeSpec w = Spec(ShapeKind::kWedge, 3.0, 1.1);
    w.wedge_angle_deg = angle;
    specs.push_back(w);
  }
  for (int cols : {1, 2, 3, 7, 50}) {
    ShapeSpec g = Spec(ShapeKind::kGrid, 2.5, -0.4);
    g.columns = cols;
    specs.push_back(g);
  }
  for (ShapeKind kind : kAllKinds) specs.push_back(Spec(kind, 0.5, 2.7));
  for (const ShapeSpec& spec : specs) {
    for (int n = 1; n <= 40; ++n) {
      INFO(ShapeName(spec.kind) << " n " << n << " spacing " << spec.spacing_m << " angle "
                                << spec.wedge_angle_deg << " columns " << spec.columns);
      const auto slots = ShapeSlots(spec, n);
      REQUIRE(slots.size() == static_cast<size_t>(n));
      for (const auto& d : slots) REQUIRE(d.allFinite());
      if (n >= 2) REQUIRE(MinPairwiseDistance(slots) >= spec.spacing_m - 1e-9);
      // Slot 0 is the front slot at the origin, except for a row of even
      // count centred on the origin (line abreast, grid of even width).
      int first_row = 1;
      if (spec.kind == ShapeKind::kLineAbreast) first_row = n;
      if (spec.kind == ShapeKind::kGrid) {
        int cols = spec.columns;
        if (cols == 0)
          while (cols * cols < n) ++cols;
        first_row = std::min(cols, n);
      }
      const bool even_row = first_row % 2 == 0;
      if (!even_row) REQUIRE(slots[0].norm() < 1e-12);
      // Nobody is ahead of the front slot (along the heading).
      const Vector2d fwd(std::cos(spec.heading_rad), std::sin(spec.heading_rad));
      for (const auto& d : slots) REQUIRE((d - slots[0]).dot(fwd) <= 1e-9);
    }
  }
}

// ---------------------------------------------------------- passage fitting

TEST_CASE("LateralExtent: a column along its axis ~0, a line abreast (n-1)*spacing",
          "[shapes][eq30]") {
  for (double psi : {0.0, 0.7, -2.5}) {
    for (int n : {1, 2, 5, 12}) {
      INFO("psi " << psi << " n " << n);
      const auto column = ShapeSlots(Spec(ShapeKind::kColumn, kS, psi), n);
      CHECK(LateralExtent(column, psi) == Approx(0.0).margin(1e-12));
      CHECK(LateralExtent(column, psi + std::numbers::pi) == Approx(0.0).margin(1e-12));
      CHECK(LateralExtent(column, psi + std::numbers::pi / 2) == Approx((n - 1) * kS));
      const auto line = ShapeSlots(Spec(ShapeKind::kLineAbreast, kS, psi), n);
      CHECK(LateralExtent(line, psi) == Approx((n - 1) * kS));
      CHECK(LateralExtent(line, psi + std::numbers::pi / 2) == Approx(0.0).margin(1e-12));
    }
  }
  // Wedge of 3 at 90°: 2·8·sin 45° across its heading.
  CHECK(LateralExtent(ShapeSlots(Spec(ShapeKind::kWedge), 3), 0.0) == Approx(16.0 * kR2));
  // Degenerate input.
  CHECK(LateralExtent(std::span<const Vector2d>(), 0.0) == 0.0);
  const std::vector<Vector2d> one{Vector2d(3, 4)};
  CHECK(LateralExtent(one, 0.0) == 0.0);
  const std::vector<Vector2d> bad{Vector2d(0, 0), Vector2d(kNaN, 1)};
  CHECK(std::isnan(LateralExtent(bad, 0.0)));
  CHECK(std::isnan(LateralExtent(one, kInf)));
}

TEST_CASE("PassageFitScale caps the lateral extent at h - delta", "[shapes][eq30]") {
  // Line abreast of 5 at 8 m: 32 m wide; a 20 m passage with 4 m margin.
  const auto line = ShapeSlots(Spec(ShapeKind::kLineAbreast), 5);
  CHECK(PassageFitScale(line, 0.0, 20.0, 4.0) == Approx(0.5));
  CHECK(PassageFitScale(line, 0.0, 36.0, 4.0) == 1.0);   // fits exactly
  CHECK(PassageFitScale(line, 0.0, 100.0, 4.0) == 1.0);  // never grows
  CHECK(PassageFitScale(line, 1.0, 20.0, 4.0) == Approx(16.0 / (32.0 * std::cos(1.0))));
  // The scaled extent is exactly h − Δ.
  const auto wedge = ShapeSlots(Spec(ShapeKind::kWedge, kS, 0.4), 7);
  const double scale = PassageFitScale(wedge, 0.4, 15.0, 3.0);
  CHECK(scale < 1.0);
  CHECK(scale * LateralExtent(wedge, 0.4) == Approx(12.0));
  CHECK(PassageFitScale(ShapeSlots(Spec(ShapeKind::kWedge), 3), 0.0, 10.0, 2.0) ==
        Approx(8.0 / (16.0 * kR2)));
  // The paper's triangle along north: same as eq. 30's pairwise cap (0.6).
  const std::vector<Vector2d> triangle{Vector2d(8.660254, 0), Vector2d(0, 5), Vector2d(0, -5)};
  CHECK(PassageFitScale(triangle, 0.0, 8.0, 2.0) == Approx(0.6));
  CHECK(PassageScale(triangle, 8.0, 2.0) == Approx(0.6).epsilon(1e-7));
  // A column along the passage always fits, however narrow.
  const auto column = ShapeSlots(Spec(ShapeKind::kColumn, kS, 0.9), 10);
  CHECK(PassageFitScale(column, 0.9, 1.0, 2.0) == 1.0);
  CHECK(PassageFitScale(column, 0.9, 0.5, 0.1) == 1.0);
  // No room: the floor.
  CHECK(PassageFitScale(line, 0.0, 4.0, 4.0) == kMinPassageScale);
  CHECK(PassageFitScale(line, 0.0, 3.0, 4.0) == kMinPassageScale);
  CHECK(PassageFitScale(line, 0.0, 4.001, 4.0) == kMinPassageScale);  // 0.001/32 < floor
  // Degenerate / non-finite input: nothing to cap.
  CHECK(PassageFitScale(line, 0.0, kNaN, 4.0) == 1.0);
  CHECK(PassageFitScale(line, 0.0, kInf, 4.0) == 1.0);
  CHECK(PassageFitScale(line, 0.0, 20.0, kNaN) == 1.0);
  CHECK(PassageFitScale(line, kNaN, 20.0, 4.0) == 1.0);
  CHECK(PassageFitScale(std::span<const Vector2d>(), 0.0, 20.0, 4.0) == 1.0);
  const std::vector<Vector2d> bad{Vector2d(0, 0), Vector2d(0, kInf)};
  CHECK(PassageFitScale(bad, 0.0, 20.0, 4.0) == 1.0);
}

// ---------------------------------------------------------------- assignment

TEST_CASE("AssignSlots matches brute force on random sets, n <= 7", "[shapes][assign]") {
  std::mt19937 rng(2014);  // Turpin et al.'s year, as a fixed seed
  for (int n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 25; ++trial) {
      INFO("n " << n << " trial " << trial);
      const auto from = RandomPoints(rng, n, 20.0);
      const auto to = RandomPoints(rng, n, 20.0);
      const auto got = AssignSlots(from, to);
      REQUIRE(got.size() == static_cast<size_t>(n));
      REQUIRE(IsPermutation(got));
      std::vector<int> perm(static_cast<size_t>(n));
      std::iota(perm.begin(), perm.end(), 0);
      double best = kInf, second = kInf;
      std::vector<int> best_perm;
      do {
        const double c = AssignmentCost(from, to, perm);
        if (c < best) {
          second = best;
          best = c;
          best_perm = perm;
        } else if (c < second) {
          second = c;
        }
      } while (std::next_permutation(perm.begin(), perm.end()));
      CHECK(AssignmentCost(from, to, got) == Approx(best).epsilon(1e-12));
      if (second > best * (1 + 1e-9)) CHECK(got == best_perm);  // unique optimum
    }
  }
}

TEST_CASE("AssignSlots: identity when from == to or shifted, n = 30 and 100", "[shapes][assign]") {
  std::mt19937 rng(7);
  for (int n : {1, 2, 30, 100}) {
    const auto p = RandomPoints(rng, n, 50.0);
    std::vector<int> identity(static_cast<size_t>(n));
    std::iota(identity.begin(), identity.end(), 0);
    CHECK(AssignSlots(p, p) == identity);
    // A common translation does not change the optimal assignment.
    std::vector<Vector2d> shifted = p;
    for (auto& d : shifted) d += Vector2d(300.0, -120.0);
    CHECK(AssignSlots(p, shifted) == identity);
  }
  for (ShapeKind kind : kAllKinds) {
    const auto slots = ShapeSlots(Spec(kind), 30);
    std::vector<int> identity(30);
    std::iota(identity.begin(), identity.end(), 0);
    CHECK(AssignSlots(slots, slots) == identity);
  }
}

TEST_CASE("AssignSlots: always a permutation, optimal against swaps, n = 30", "[shapes][assign]") {
  std::mt19937 rng(30);
  for (int trial = 0; trial < 10; ++trial) {
    const auto from = RandomPoints(rng, 30, 40.0);
    const auto to = RandomPoints(rng, 30, 40.0);
    const auto got = AssignSlots(from, to);
    REQUIRE(IsPermutation(got));
    // No exchange of two vehicles' slots lowers the cost (a necessary
    // condition of optimality; the CAPT property rests on it).
    const double cost = AssignmentCost(from, to, got);
    for (size_t i = 0; i < got.size(); ++i) {
      for (size_t j = i + 1; j < got.size(); ++j) {
        std::vector<int> swapped = got;
        std::swap(swapped[i], swapped[j]);
        REQUIRE(AssignmentCost(from, to, swapped) >= cost - 1e-9);
      }
    }
    // Deterministic.
    CHECK(AssignSlots(from, to) == got);
  }
  // Coincident targets (ties): still a permutation, and deterministic.
  const std::vector<Vector2d> from{Vector2d(0, 0), Vector2d(1, 0), Vector2d(2, 0)};
  const std::vector<Vector2d> same(3, Vector2d(5, 5));
  const auto tie = AssignSlots(from, same);
  CHECK(IsPermutation(tie));
  CHECK(AssignSlots(from, same) == tie);
  CHECK(AssignSlots(std::span<const Vector2d>(), std::span<const Vector2d>()).empty());
}

TEST_CASE("AssignSlots rejects mismatched sizes and non-finite points", "[shapes][assign]") {
  using Catch::Matchers::Contains;
  const std::vector<Vector2d> three(3, Vector2d(0, 0));
  const std::vector<Vector2d> two{Vector2d(0, 0), Vector2d(1, 0)};
  CHECK_THROWS_WITH(AssignSlots(three, two), Contains("3") && Contains("2"));
  CHECK_THROWS_AS(AssignSlots(two, three), std::invalid_argument);
  const std::vector<Vector2d> bad{Vector2d(0, 0), Vector2d(kNaN, 0)};
  CHECK_THROWS_WITH(AssignSlots(two, bad), Contains("to[1]"));
  CHECK_THROWS_WITH(AssignSlots(bad, two), Contains("from[1]"));
}

TEST_CASE("CAPT: grid -> column with the optimal assignment keeps vehicles apart",
          "[shapes][assign][capt]") {
  // 30 vehicles, 8 m spacing: a 6 × 5 grid (heading north) reforms into a
  // column heading north, east or south. Turpin et al. 2014: along the
  // synchronised straight lines no two vehicles come closer than D/√2,
  // D = 8 m the start and goal separation (5.657 m).
  const double bound = kS / std::numbers::sqrt2;
  const auto grid = ShapeSlots(Spec(ShapeKind::kGrid), 30);
  REQUIRE(MinPairwiseDistance(grid) == Approx(kS));
  std::vector<int> identity(30);
  std::iota(identity.begin(), identity.end(), 0);
  for (double psi : {0.0, std::numbers::pi / 2, std::numbers::pi}) {
    const auto column = ShapeSlots(Spec(ShapeKind::kColumn, kS, psi), 30);
    const auto capt = AssignSlots(grid, column);
    REQUIRE(IsPermutation(capt));
    // The optimality condition behind the bound: (x_i − x_j)·(g_i − g_j) >= 0.
    for (size_t i = 0; i < 30; ++i)
      for (size_t j = i + 1; j < 30; ++j)
        REQUIRE((grid[i] - grid[j])
                    .dot(column[static_cast<size_t>(capt[i])] -
                         column[static_cast<size_t>(capt[j])]) >= -1e-9);
    const double d_capt = MinBlendDistance(grid, column, capt, 200);
    const double d_capt_exact = ExactMinBlendDistance(grid, column, capt);
    const double d_identity = MinBlendDistance(grid, column, identity, 200);
    const double d_identity_exact = ExactMinBlendDistance(grid, column, identity);
    INFO("column heading " << psi << ": min distance along the blend (200 samples / exact): CAPT "
                           << d_capt << " / " << d_capt_exact << " m, identity " << d_identity
                           << " / " << d_identity_exact << " m");
    CHECK(d_capt >= bound - 1e-9);
    CHECK(d_capt_exact >= bound - 1e-9);
    CHECK(d_capt_exact == Approx(bound));  // tight: a pair of a row meets it
    CHECK(d_capt >= d_identity);
    CHECK(AssignmentCost(grid, column, capt) <=
          AssignmentCost(grid, column, identity) * (1 + 1e-12));
    if (psi == 0.0) {
      // The grid's rows already come front to back, so the identity is an
      // optimal assignment here too (the cost ties) and is as safe.
      CHECK(AssignmentCost(grid, column, capt) == Approx(AssignmentCost(grid, column, identity)));
    } else {
      // Turned or reversed, the identity sends vehicles through each other.
      CHECK(d_identity_exact < 0.5);
    }
  }

  // The same through FormationSchedule's quintic blend (same straight
  // segments, a common timing), sampled in time: grid → reversed column.
  const auto column = ShapeSlots(Spec(ShapeKind::kColumn, kS, std::numbers::pi), 30);
  const auto capt = AssignSlots(grid, column);
  std::vector<Vector2d> target(30);
  for (size_t k = 0; k < 30; ++k) target[k] = column[static_cast<size_t>(capt[k])];
  const FormationSchedule schedule(grid, {FormationStage{5.0, 20.0, target}});
  double d_schedule = kInf;
  std::vector<Vector2d> p(30);
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.1;
    for (int k = 0; k < 30; ++k) p[static_cast<size_t>(k)] = schedule.Offset(k, t);
    d_schedule = std::min(d_schedule, MinPairwiseDistance(p));
  }
  INFO("schedule min distance " << d_schedule << " m");
  CHECK(d_schedule >= bound - 1e-9);
}

// ---------------------------------------------------------------- blending

TEST_CASE("SmoothStep5: values, symmetry, clamping and C1 continuity", "[shapes]") {
  CHECK(SmoothStep5(0.0) == 0.0);
  CHECK(SmoothStep5(1.0) == 1.0);
  CHECK(SmoothStep5(0.5) == Approx(0.5).epsilon(1e-15));
  CHECK(SmoothStep5(0.25) == Approx(0.103515625).epsilon(1e-15));
  CHECK(SmoothStep5Rate(0.5) == Approx(1.875).epsilon(1e-15));
  CHECK(SmoothStep5Rate(0.25) == Approx(30.0 * 0.1875 * 0.1875).epsilon(1e-15));
  CHECK(SmoothStep5(-3.0) == 0.0);
  CHECK(SmoothStep5(7.0) == 1.0);
  CHECK(SmoothStep5(kNaN) == 0.0);
  CHECK(SmoothStep5(-kInf) == 0.0);
  CHECK(SmoothStep5(kInf) == 1.0);
  CHECK(SmoothStep5Rate(-0.1) == 0.0);
  CHECK(SmoothStep5Rate(1.1) == 0.0);
  CHECK(SmoothStep5Rate(kNaN) == 0.0);
  double prev = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double tau = i / 1000.0;
    INFO("tau " << tau);
    CHECK(SmoothStep5(1.0 - tau) == Approx(1.0 - SmoothStep5(tau)).margin(1e-15));
    REQUIRE(SmoothStep5(tau) >= prev);  // monotone
    prev = SmoothStep5(tau);
    // The rate is the derivative (central difference, clamped outside).
    const double h = 1e-6;
    const double fd = (SmoothStep5(tau + h) - SmoothStep5(tau - h)) / (2 * h);
    CHECK(SmoothStep5Rate(tau) == Approx(fd).margin(1e-8));
  }
  // C¹ (and C²) at the ends: value and rate meet the constants outside.
  const double e = 1e-5;
  CHECK(SmoothStep5(e) < 1e-13);
  CHECK(1.0 - SmoothStep5(1.0 - e) < 1e-13);
  CHECK(SmoothStep5Rate(e) < 1e-8);
  CHECK(SmoothStep5Rate(1.0 - e) < 1e-8);
  CHECK((SmoothStep5Rate(e) - SmoothStep5Rate(0.0)) / e < 1e-3);  // acceleration → 0
  CHECK(SmoothStep5Rate(1.0) == 0.0);
}

// ---------------------------------------------------------------- schedule

struct ScheduleFixture {
  // Two vehicles: A → B over [10, 15], jump to C at 20, C → D over [30, 34].
  std::vector<Vector2d> a{Vector2d(0, 0), Vector2d(-8, 0)};
  std::vector<Vector2d> b{Vector2d(0, 4), Vector2d(0, -4)};
  std::vector<Vector2d> c{Vector2d(2, 2), Vector2d(-6, -6)};
  std::vector<Vector2d> d{Vector2d(-10, 0), Vector2d(10, 0)};
  FormationSchedule schedule{
      a,
      {FormationStage{10.0, 5.0, b}, FormationStage{20.0, 0.0, c}, FormationStage{30.0, 4.0, d}}};
};

TEST_CASE("FormationSchedule: offsets before, during and after each stage", "[shapes][eq29]") {
  const ScheduleFixture f;
  const FormationSchedule& s = f.schedule;
  REQUIRE(s.size() == 2);
  CHECK(s.initial() == f.a);
  CHECK(s.stages().size() == 3);
  for (int k = 0; k < 2; ++k) {
    const auto uk = static_cast<size_t>(k);
    INFO("vehicle " << k);
    CHECK(s.Offset(k, -100.0) == f.a[uk]);
    CHECK(s.Offset(k, 9.999) == f.a[uk]);
    CHECK(s.Offset(k, 10.0) == f.a[uk]);
    CHECK((s.Offset(k, 12.5) - 0.5 * (f.a[uk] + f.b[uk])).norm() < 1e-12);
    CHECK((s.Offset(k, 11.0) - (f.a[uk] + 0.05792 * (f.b[uk] - f.a[uk]))).norm() < 1e-12);
    CHECK(s.Offset(k, 15.0) == f.b[uk]);
    CHECK(s.Offset(k, 19.999) == f.b[uk]);
    CHECK(s.Offset(k, 20.0) == f.c[uk]);  // the jump holds from at_s on
    CHECK(s.Offset(k, 29.0) == f.c[uk]);
    CHECK((s.Offset(k, 32.0) - 0.5 * (f.c[uk] + f.d[uk])).norm() < 1e-12);
    CHECK(s.Offset(k, 34.0) == f.d[uk]);
    CHECK(s.Offset(k, 1e9) == f.d[uk]);
    // Rate: zero outside the transitions, and at the jump.
    for (double t : {0.0, 9.99, 15.0, 17.0, 20.0, 25.0, 34.0, 50.0})
      CHECK(s.Rate(k, t) == Vector2d::Zero());
    CHECK((s.Rate(k, 12.5) - 1.875 / 5.0 * (f.b[uk] - f.a[uk])).norm() < 1e-12);
  }
  CHECK_FALSE(s.InTransition(9.99));
  CHECK(s.InTransition(10.0));
  CHECK(s.InTransition(14.99));
  CHECK_FALSE(s.InTransition(15.0));
  CHECK_FALSE(s.InTransition(20.0));  // a jump has no transition
  CHECK(s.InTransition(30.0));
  CHECK(s.InTransition(33.9));
  CHECK_FALSE(s.InTransition(34.0));
  CHECK(s.LastChangeEnd(5.0) == -kInf);
  CHECK(s.LastChangeEnd(14.9) == -kInf);
  CHECK(s.LastChangeEnd(15.0) == 15.0);
  CHECK(s.LastChangeEnd(19.9) == 15.0);
  CHECK(s.LastChangeEnd(20.0) == 20.0);
  CHECK(s.LastChangeEnd(33.0) == 20.0);
  CHECK(s.LastChangeEnd(40.0) == 34.0);
  CHECK(s.TargetAt(5.0) == f.a);
  CHECK(s.TargetAt(10.0) == f.b);
  CHECK(s.TargetAt(17.0) == f.b);
  CHECK(s.TargetAt(20.0) == f.c);
  CHECK(s.TargetAt(31.0) == f.d);
  CHECK(s.TargetAt(100.0) == f.d);
}

TEST_CASE("FormationSchedule: continuous at the stage boundaries, rate = dOffset/dt",
          "[shapes][eq29]") {
  const ScheduleFixture f;
  const FormationSchedule& s = f.schedule;
  const double eps = 1e-6;
  for (int k = 0; k < 2; ++k) {
    for (double t : {10.0, 15.0, 30.0, 34.0}) {
      INFO("vehicle " << k << " boundary " << t);
      CHECK((s.Offset(k, t + eps) - s.Offset(k, t - eps)).norm() < 1e-12);
      CHECK(s.Rate(k, t + eps).norm() < 1e-9);
      CHECK(s.Rate(k, t - eps).norm() < 1e-9);
    }
    // Only the zero-duration stage jumps.
    CHECK((s.Offset(k, 20.0) - s.Offset(k, 20.0 - eps)).norm() ==
          Approx((f.c[static_cast<size_t>(k)] - f.b[static_cast<size_t>(k)]).norm()));
    // Rate against a central difference of Offset, through both transitions.
    for (double t = 10.01; t < 34.0; t += 0.37) {
      if (t > 14.99 && t < 30.01) continue;
      const double h = 1e-5;
      const Vector2d fd = (s.Offset(k, t + h) - s.Offset(k, t - h)) / (2 * h);
      INFO("vehicle " << k << " t " << t);
      CHECK((s.Rate(k, t) - fd).norm() < 1e-6);
    }
  }
}

TEST_CASE("FormationSchedule: out-of-range vehicle or time gives zero", "[shapes][eq29]") {
  const ScheduleFixture f;
  const FormationSchedule& s = f.schedule;
  for (int k : {-1, 2, 1000}) {
    CHECK(s.Offset(k, 12.0) == Vector2d::Zero());
    CHECK(s.Rate(k, 12.0) == Vector2d::Zero());
  }
  for (double t : {kNaN, kInf, -kInf}) {
    CHECK(s.Offset(0, t) == Vector2d::Zero());
    CHECK(s.Rate(0, t) == Vector2d::Zero());
    CHECK_FALSE(s.InTransition(t));
    CHECK(s.LastChangeEnd(t) == -kInf);
    CHECK(s.TargetAt(t) == f.a);
  }
  const FormationSchedule empty;
  CHECK(empty.size() == 0);
  CHECK(empty.Offset(0, 1.0) == Vector2d::Zero());
  CHECK_FALSE(empty.InTransition(1.0));
  CHECK(empty.LastChangeEnd(1.0) == -kInf);
  CHECK(empty.TargetAt(1.0).empty());
  // No stages: the initial offsets forever.
  const FormationSchedule fixed(f.a, {});
  CHECK(fixed.Offset(1, 123.0) == f.a[1]);
  CHECK(fixed.TargetAt(123.0) == f.a);
  // Two back-to-back stages: the second starts where the first ended.
  const FormationSchedule chain(f.a,
                                {FormationStage{0.0, 2.0, f.b}, FormationStage{2.0, 2.0, f.c}});
  CHECK(chain.Offset(0, 2.0) == f.b[0]);
  CHECK((chain.Offset(0, 2.0 - 1e-7) - f.b[0]).norm() < 1e-12);
  CHECK(chain.InTransition(2.0));
  CHECK(chain.LastChangeEnd(2.0) == 2.0);
}

TEST_CASE("FormationSchedule rejects bad stages, naming the index and field", "[shapes][eq29]") {
  using Catch::Matchers::Contains;
  const std::vector<Vector2d> a{Vector2d(0, 0), Vector2d(-8, 0)};
  const std::vector<Vector2d> b{Vector2d(0, 4), Vector2d(0, -4)};
  // Overlap: stage 1 starts before stage 0 ends (at 15).
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{10, 5, b}, FormationStage{12, 1, a}}),
                    Contains("stages[1].at_s") && Contains("12") && Contains("15"));
  // Decreasing start.
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{10, 0, b}, FormationStage{3, 0, a}}),
                    Contains("stages[1].at_s") && Contains("3"));
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{1, 1, b}, FormationStage{5, -2, a}}),
                    Contains("stages[1].duration_s") && Contains("-2"));
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{kNaN, 1, b}}),
                    Contains("stages[0].at_s") && Contains("nan"));
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{0, kInf, b}}),
                    Contains("stages[0].duration_s") && Contains("inf"));
  const std::vector<Vector2d> three{Vector2d(0, 0), Vector2d(1, 0), Vector2d(2, 0)};
  CHECK_THROWS_WITH(
      FormationSchedule(
          a, {FormationStage{0, 1, b}, FormationStage{2, 1, b}, FormationStage{4, 1, three}}),
      Contains("stages[2].offsets") && Contains("3 entries") && Contains("must have 2"));
  const std::vector<Vector2d> bad{Vector2d(0, 0), Vector2d(0, kNaN)};
  CHECK_THROWS_WITH(FormationSchedule(a, {FormationStage{0, 1, bad}}),
                    Contains("stages[0].offsets") && Contains("[1]"));
  CHECK_THROWS_WITH(FormationSchedule(bad, {}), Contains("initial[1]"));
  // Touching stages and zero durations are fine.
  CHECK_NOTHROW(FormationSchedule(
      a, {FormationStage{0, 2, b}, FormationStage{2, 0, a}, FormationStage{2, 3, b}}));
}

}  // namespace
}  // namespace shoal
