// SPDX-License-Identifier: Apache-2.0
#pragma once
// The reference trajectory x_L of the leader (eq. 11): a waypoint path with
// corners rounded by circular arcs, travelled at constant speed.

#include <span>
#include <vector>

#include "control/measurement.hpp"
#include "model/types.hpp"

namespace shoal {

class ReferencePath {
 public:
  /// waypoints: NED (m), at least 2, consecutive points distinct. Each inner
  /// corner is replaced by a tangent circular arc of radius corner_radius
  /// (reduced where the neighbouring segments are too short). Throws
  /// std::invalid_argument on bad input.
  ReferencePath(std::span<const Vector2d> waypoints, double speed_mps, double corner_radius);

  double length() const { return total_; }
  double speed() const { return speed_; }

  /// Reference state at run time t: s = min(v t, length); before the end the
  /// velocity is v along the tangent, after it the reference holds still.
  ReferenceState At(double t_s) const;
  /// Geometry at arc length s: position, heading and curvature (1/m, positive
  /// when turning to starboard, i.e. heading increasing).
  void Geometry(double s, Vector2d& p, double& psi, double& kappa) const;

 private:
  struct Piece {
    double s0, len;
    Vector2d p0;   // start point
    double psi0;   // heading at start
    double kappa;  // 0 for lines
  };
  std::vector<Piece> pieces_;
  double total_ = 0.0;
  double speed_;
};

}  // namespace shoal
