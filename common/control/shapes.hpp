// SPDX-License-Identifier: Apache-2.0
#pragma once
// Formation shapes and slot assignment (generalised from the paper's fixed
// triangle): the offsets δ_k a formation holds in eq. 12 and that the
// schedule of control/formation.hpp (eq. 29) blends between.
//
// Frames and units. A formation offset δ_k is a 2-D NED vector (x north,
// y east, metres), fixed in the world frame: vehicle k is asked to hold
// η_k − δ_k in consensus with the others (eq. 29). A shape is first laid out
// in its own shape frame S (x forward, y starboard, metres) and then rotated
// into NED by the formation heading ψ_f (rad, clockwise from north, the
// direction the shape's front points):  δ_k = Rot2(ψ_f) · p_k_S.

#include <span>
#include <string>
#include <vector>

#include "model/types.hpp"

namespace shoal {

enum class ShapeKind { kLineAbreast, kColumn, kWedge, kDiamond, kCircle, kGrid };

/// Parses "line_abreast" | "column" | "wedge" | "v" (alias of "wedge") |
/// "diamond" | "circle" | "grid" (exact, lower case). Throws
/// std::invalid_argument naming the text and listing the valid names.
ShapeKind ParseShapeKind(const std::string& name);

/// The canonical name ParseShapeKind accepts ("wedge" for kWedge);
/// "unknown" for a value outside the enum.
const char* ShapeName(ShapeKind kind);

/// A formation shape: kind, size and orientation.
struct ShapeSpec {
  ShapeKind kind = ShapeKind::kWedge;
  double spacing_m = 8.0;         ///< distance between neighbouring slots (m), finite, > 0
  double wedge_angle_deg = 90.0;  ///< full opening angle α of a wedge/V (deg), in (0, 180)
  int columns = 0;                ///< grid columns, >= 0; 0 = ceil(sqrt(n))
  double heading_rad = 0.0;       ///< ψ_f, where the front points (rad, NED), finite
  /// Throws std::invalid_argument "ShapeSpec: '<field>' = <value>: <rule>".
  void Validate() const;
};

/// The n slots of a shape (n >= 1) as NED offsets (m), δ_k = Rot2(ψ_f)·p_k_S
/// with p_k_S in the shape frame (x forward, y starboard), s = spacing_m.
/// "Centre-out" order below means lateral positions taken nearest the
/// centre line first, starboard before port at equal distance.
///  - line abreast: one row across the heading, neighbours s apart, centred
///    on the origin: y = 0, +s, −s, +2s, −2s, … for odd n (slot 0 at the
///    origin); y = +s/2, −s/2, +3s/2, −3s/2, … for even n (no slot at the
///    origin: slot 0 is the starboard one of the middle pair). x = 0.
///  - column: p_k_S = (−k·s, 0), one behind the other along −heading.
///  - wedge/V: apex slot 0 at the origin; slot k >= 1 has rank r = ⌈k/2⌉ and
///    lies on the starboard arm for odd k, the port arm for even k:
///      p_k_S = r·d·(−cos(α/2), ±sin(α/2)),  d = s / min(1, 2·sin(α/2)).
///    For α >= 60° the arm step d is s; for a narrower V it grows so the two
///    rank-1 slots stay s apart (otherwise they would be 2·s·sin(α/2) < s).
///  - diamond: the square lattice of pitch s rotated 45°, front vertex at the
///    origin. Lattice point (i, j), i, j >= 0, sits at
///      p_S = s·(i·(−√½, +√½) + j·(−√½, −√½))
///    (i steps back to starboard, j back to port). Slots fill rings
///    m = max(i, j) = 0, 1, 2, …; inside ring m the order is (m,0), (0,m),
///    (m,1), (1,m), …, (m,m−1), (m−1,m), (m,m): front to back, starboard
///    before port. A full diamond has (m+1)² slots: 4 = front, starboard,
///    port, back (the back one s·√2 behind the front); 9 = rows 1-2-3-2-1.
///  - circle: a ring of radius R = s / (2·sin(π/n)) (chord between ring
///    neighbours = s) centred at (−R, 0), so slot 0 is the ring's front
///    point at the origin and the ring lies behind it. Slot k at the ring
///    angle φ = ±⌈k/2⌉·2π/n from the front (+ starboard for odd k, − port
///    for even k): p_k_S = (−R + R·cos φ, R·sin φ). n = 1: the origin;
///    n = 2: (0,0) and (−s,0).
///  - grid: rows of c = columns (or ⌈√n⌉ when 0) slots; row r = ⌊k/c⌋ lies
///    at x = −r·s and is laid out as a line abreast of its own slot count
///    (centre-out, centred across), so the last, partial row is centred
///    too. A grid with c >= n is the line abreast.
/// In every shape the minimum distance between two slots is >= s.
/// Throws std::invalid_argument for n < 1 or an invalid spec (Validate()).
std::vector<Vector2d> ShapeSlots(const ShapeSpec& spec, int n);

/// Optimal assignment of vehicles to new slots: the permutation σ
/// minimising Σ_k ‖from[k] − to[σ(k)]‖² (linear sum assignment, solved by
/// the Hungarian / Kuhn–Munkres method with potentials and shortest
/// augmenting paths, O(n³)). result[k] = index into `to` of the slot taken by
/// vehicle k (now at from[k]).
///
/// With synchronised straight-line motion from[k] → to[σ(k)] (all vehicles
/// start and arrive together, e.g. the SmoothStep5 blend of
/// FormationSchedule in control/formation.hpp) the min-sum-of-squares
/// assignment keeps the paths from crossing: optimality gives
/// (from_i − from_j)·(to_σi − to_σj) >= 0 for every pair, so two vehicles
/// never come closer than D/√2, D being the smaller of the minimum start and
/// goal separations ([Turpin, Michael & Kumar 2014], "CAPT: Concurrent
/// assignment and planning of trajectories for multiple robots", IJRR 33(1),
/// Thm. 1 and its proof).
///
/// Deterministic: vehicles are inserted in index order and, on equal reduced
/// cost, the lowest slot index wins, so identical input gives identical
/// output (from == to with distinct points gives the identity).
/// Throws std::invalid_argument when from.size() != to.size() or a point is
/// not finite. Empty input gives an empty result.
std::vector<int> AssignSlots(std::span<const Vector2d> from, std::span<const Vector2d> to);

}  // namespace shoal
