// SPDX-License-Identifier: Apache-2.0
#include "control/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shoal {
namespace {

constexpr const char* kValidShapeNames = "line_abreast, column, wedge, v, diamond, circle, grid";

template <typename T>
void Require(bool ok, const char* where, const char* field, const T& value, const char* rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << where << ": '" << field << "' = " << value << ": " << rule;
  throw std::invalid_argument(msg.str());
}

std::string Format(const Vector2d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ")";
  return s.str();
}

/// Lateral position (in units of spacing) of the q-th of `count` slots of a
/// row centred on 0, taken centre-out, starboard (+) before port (−):
/// odd count 0, +1, −1, +2, −2, …; even count +½, −½, +3/2, −3/2, ….
double CentreOut(int q, int count) {
  if (count % 2 == 1) {
    if (q == 0) return 0.0;
    const int rank = (q + 1) / 2;
    return (q % 2 == 1) ? rank : -rank;
  }
  const int rank = q / 2;
  const double half = rank + 0.5;
  return (q % 2 == 0) ? half : -half;
}

/// Smallest c with c² >= n (n >= 1), in integers.
int CeilSqrt(int n) {
  int c = static_cast<int>(std::sqrt(static_cast<double>(n)));
  while (c > 1 && (c - 1) * (c - 1) >= n) --c;
  while (c * c < n) ++c;
  return std::max(c, 1);
}

// The shapes, one function each: the n slots in the shape frame S (x
// forward, y starboard, m), s = spacing_m (m); the layouts are those of
// ShapeSlots in shapes.hpp.

/// Line abreast: one row across the heading, centre-out.
std::vector<Vector2d> LineAbreast(double s, int n) {
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) p_S.emplace_back(0.0, s * CentreOut(k, n));
  return p_S;
}

/// Column: one behind the other, s apart.
std::vector<Vector2d> Column(double s, int n) {
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) p_S.emplace_back(-s * k, 0.0);
  return p_S;
}

/// Wedge/V of full opening angle wedge_angle_deg (deg): the apex, then rank
/// by rank, starboard arm before port.
std::vector<Vector2d> Wedge(double s, double wedge_angle_deg, int n) {
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  const double half = 0.5 * wedge_angle_deg * std::numbers::pi / 180.0;
  // Arm step: s, or more for α < 60° so the rank-1 pair is s apart.
  const double step = s / std::min(1.0, 2.0 * std::sin(half));
  const Vector2d arm_S(-std::cos(half), std::sin(half));  // starboard arm
  p_S.emplace_back(0.0, 0.0);
  for (int k = 1; k < n; ++k) {
    const int rank = (k + 1) / 2;
    const double side = (k % 2 == 1) ? 1.0 : -1.0;
    p_S.emplace_back(rank * step * arm_S.x(), side * rank * step * arm_S.y());
  }
  return p_S;
}

/// Diamond: the square lattice of pitch s turned 45°, filled ring by ring.
std::vector<Vector2d> Diamond(double s, int n) {
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  const double h = s * std::numbers::sqrt2 / 2.0;
  auto add = [&](int i, int j) {
    if (static_cast<int>(p_S.size()) < n) p_S.emplace_back(-h * (i + j), h * (i - j));
  };
  add(0, 0);
  for (int ring = 1; static_cast<int>(p_S.size()) < n; ++ring) {
    for (int j = 0; j < ring; ++j) {
      add(ring, j);  // back-starboard edge of the ring
      add(j, ring);  // back-port edge
    }
    add(ring, ring);  // the ring's back vertex
  }
  return p_S;
}

/// Circle: a ring with chords s behind its front point, alternately
/// starboard and port of it.
std::vector<Vector2d> Circle(double s, int n) {
  if (n == 1) return {Vector2d(0.0, 0.0)};
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  const double step = 2.0 * std::numbers::pi / n;
  const double radius = s / (2.0 * std::sin(std::numbers::pi / n));
  for (int k = 0; k < n; ++k) {
    const int rank = (k + 1) / 2;
    const double phi = ((k % 2 == 1) ? 1.0 : -1.0) * rank * step;
    p_S.emplace_back(radius * (std::cos(phi) - 1.0), radius * std::sin(phi));
  }
  return p_S;
}

/// Grid of `columns` (0: ⌈√n⌉) per row, each row a centred line abreast.
std::vector<Vector2d> Grid(double s, int columns, int n) {
  std::vector<Vector2d> p_S;
  p_S.reserve(static_cast<std::size_t>(n));
  const int cols = columns > 0 ? columns : CeilSqrt(n);
  for (int k = 0; k < n; ++k) {
    const int row = k / cols;
    const int q = k - row * cols;
    const int count = std::min(cols, n - row * cols);
    p_S.emplace_back(-s * row, s * CentreOut(q, count));
  }
  return p_S;
}

/// Slots of `spec` in the shape frame S (x forward, y starboard, metres).
std::vector<Vector2d> SlotsInShapeFrame(const ShapeSpec& spec, int n) {
  const double s = spec.spacing_m;
  switch (spec.kind) {
    case ShapeKind::kLineAbreast:
      return LineAbreast(s, n);
    case ShapeKind::kColumn:
      return Column(s, n);
    case ShapeKind::kWedge:
      return Wedge(s, spec.wedge_angle_deg, n);
    case ShapeKind::kDiamond:
      return Diamond(s, n);
    case ShapeKind::kCircle:
      return Circle(s, n);
    case ShapeKind::kGrid:
      return Grid(s, spec.columns, n);
  }
  return {};
}

}  // namespace

ShapeKind ParseShapeKind(const std::string& name) {
  if (name == "line_abreast") return ShapeKind::kLineAbreast;
  if (name == "column") return ShapeKind::kColumn;
  if (name == "wedge" || name == "v") return ShapeKind::kWedge;
  if (name == "diamond") return ShapeKind::kDiamond;
  if (name == "circle") return ShapeKind::kCircle;
  if (name == "grid") return ShapeKind::kGrid;
  throw std::invalid_argument("formation shape '" + name + "' is not one of: " + kValidShapeNames);
}

const char* ShapeName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kLineAbreast:
      return "line_abreast";
    case ShapeKind::kColumn:
      return "column";
    case ShapeKind::kWedge:
      return "wedge";
    case ShapeKind::kDiamond:
      return "diamond";
    case ShapeKind::kCircle:
      return "circle";
    case ShapeKind::kGrid:
      return "grid";
  }
  return "unknown";
}

void ShapeSpec::Validate() const {
  constexpr const char* kWhere = "ShapeSpec";
  const int k = static_cast<int>(kind);
  Require(k >= 0 && k <= static_cast<int>(ShapeKind::kGrid), kWhere, "kind", k,
          "must be a ShapeKind");
  Require(std::isfinite(spacing_m) && spacing_m > 0.0, kWhere, "spacing_m", spacing_m,
          "must be finite and > 0");
  Require(std::isfinite(wedge_angle_deg) && wedge_angle_deg > 0.0 && wedge_angle_deg < 180.0,
          kWhere, "wedge_angle_deg", wedge_angle_deg, "must be in (0, 180)");
  Require(columns >= 0, kWhere, "columns", columns, "must be >= 0 (0 = ceil(sqrt(n)))");
  Require(std::isfinite(heading_rad), kWhere, "heading_rad", heading_rad, "must be finite");
}

std::vector<Vector2d> ShapeSlots(const ShapeSpec& spec, int n) {
  spec.Validate();
  Require(n >= 1, "ShapeSlots", "n", n, "must be >= 1");
  std::vector<Vector2d> delta = SlotsInShapeFrame(spec, n);
  const Matrix2d R_NS = Rot2(spec.heading_rad);
  for (Vector2d& d : delta) d = R_NS * d;
  return delta;
}

std::vector<int> AssignSlots(std::span<const Vector2d> from, std::span<const Vector2d> to) {
  if (from.size() != to.size()) {
    std::ostringstream msg;
    msg << "AssignSlots: from has " << from.size() << " points but to has " << to.size()
        << " (must be equal)";
    throw std::invalid_argument(msg.str());
  }
  for (std::size_t k = 0; k < from.size(); ++k) {
    if (!from[k].allFinite())
      throw std::invalid_argument("AssignSlots: from[" + std::to_string(k) +
                                  "] = " + Format(from[k]) + ": must be finite");
    if (!to[k].allFinite())
      throw std::invalid_argument("AssignSlots: to[" + std::to_string(k) + "] = " + Format(to[k]) +
                                  ": must be finite");
  }
  const int n = static_cast<int>(from.size());
  if (n == 0) return {};

  // cost(i, j), 1-based: vehicle i to slot j.
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> cost(un * un);
  for (std::size_t i = 0; i < un; ++i)
    for (std::size_t j = 0; j < un; ++j) cost[i * un + j] = (from[i] - to[j]).squaredNorm();
  auto a = [&](int i, int j) {
    return cost[static_cast<std::size_t>(i - 1) * un + static_cast<std::size_t>(j - 1)];
  };

  // Kuhn–Munkres with row/column potentials u, v and Dijkstra-like shortest
  // augmenting paths (one per vehicle, O(n²) each). Column 0 is a virtual
  // slot; slot_owner[j] is the vehicle (1-based) holding slot j, 0 if none.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(un + 1, 0.0), v(un + 1, 0.0), min_v(un + 1);
  std::vector<int> slot_owner(un + 1, 0), way(un + 1, 0);
  std::vector<char> used(un + 1);
  for (int i = 1; i <= n; ++i) {
    slot_owner[0] = i;
    int j0 = 0;
    std::fill(min_v.begin(), min_v.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = slot_owner[static_cast<std::size_t>(j0)];
      double step = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (used[uj]) continue;
        const double reduced = a(i0, j) - u[static_cast<std::size_t>(i0)] - v[uj];
        if (reduced < min_v[uj]) {
          min_v[uj] = reduced;
          way[uj] = j0;
        }
        if (min_v[uj] < step) {  // strict: the lowest slot index wins a tie
          step = min_v[uj];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= un; ++j) {
        if (used[j]) {
          u[static_cast<std::size_t>(slot_owner[j])] += step;
          v[j] -= step;
        } else {
          min_v[j] -= step;
        }
      }
      j0 = j1;
    } while (slot_owner[static_cast<std::size_t>(j0)] != 0);
    do {  // flip the augmenting path
      const int j1 = way[static_cast<std::size_t>(j0)];
      slot_owner[static_cast<std::size_t>(j0)] = slot_owner[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }

  std::vector<int> slot_of(un, -1);
  for (std::size_t j = 1; j <= un; ++j)
    slot_of[static_cast<std::size_t>(slot_owner[j] - 1)] = static_cast<int>(j - 1);
  return slot_of;
}

}  // namespace shoal
