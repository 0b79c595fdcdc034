// SPDX-License-Identifier: Apache-2.0
#pragma once
// The local measurement a drone's on-board computer receives each control
// step (domain type; the DDS `Measurement` topic converts to this at the edge).
// Everything is relative or own-state except the optional positioning fix
// (Assumption 2: only the leader has one). Capacities are fixed so a
// measurement never allocates.

#include <array>
#include <cstdint>

#include "model/types.hpp"

namespace shoal {

inline constexpr int kMaxNeighbours = 32;
inline constexpr int kMaxObstacles = 16;
inline constexpr int kMaxAcoustic = 8;
inline constexpr int kMaxLost = 64;

/// Camera observation of neighbour j by drone i. Poses relative, in i's body
/// frame at the observation time.
struct NeighbourObservation {
  int id = 0;
  Vector2d p_ij_b = Vector2d::Zero();  ///< position of j relative to i, i's body frame (m)
  double psi_ij = 0.0;                 ///< heading of j minus heading of i, wrapped (rad)
  /// Velocity of j relative to i: the NED velocity difference (j − i) expressed
  /// in i's body frame (m/s); what the camera's tracking filter estimates.
  Vector2d v_ij_b = Vector2d::Zero();
  double r_ij = 0.0;     ///< yaw rate of j minus yaw rate of i (rad/s)
  double stamp_s = 0.0;  ///< time the image was taken (s, run clock)
  /// 6-DOF only (zero in 3 DOF): depth of j minus depth of i, NED z (m), and
  /// its rate, the difference of the NED vertical velocities (m/s).
  double dz = 0.0;
  double dz_rate = 0.0;
};

/// Sonar contact of an obstacle (Assumption 4).
struct ObstacleObservation {
  Vector2d p_io_b = Vector2d::Zero();  ///< obstacle centre relative to the drone, body frame (m)
  double radius = 0.0;                 ///< obstacle radius (m)
  /// Velocity of the obstacle relative to the drone: the NED velocity
  /// difference (obstacle − drone) in the drone's body frame (m/s); the
  /// sonar's tracker estimates it. A fixed obstacle has v_io_b = −(own velocity).
  Vector2d v_io_b = Vector2d::Zero();
  /// The sonar's classifier calls this contact a live vehicle's hull, one
  /// the camera does not see (out of its range or field of view). A drone
  /// keeps its collision-avoidance distance from it (eq. 27) as from the
  /// vehicles its camera sees; it is no obstacle (no repulsion, no detour).
  /// A lost vehicle, adrift, is an obstacle (hull = false).
  bool hull = false;
};

/// Narrow area ahead (Assumption 5), along the drone's heading.
struct PassageObservation {
  bool valid = false;
  double width = 0.0;        ///< h, smallest width (m)
  double delta = 0.0;        ///< Δ, safety margin for the vehicles' size (m)
  double to_entrance = 0.0;  ///< along-track distance to the entrance, negative once inside (m)
  double length = 0.0;       ///< passage length along its axis (m)
  double axis_psi =
      0.0;  ///< heading of the axis (entrance → exit) minus own heading, wrapped (rad)
};

/// State of the reference trajectory x_L (NED), given to the leader.
struct ReferenceState {
  Vector2d p_n = Vector2d::Zero();  ///< position (m)
  double psi = 0.0;                 ///< heading (rad)
  Vector2d v_n = Vector2d::Zero();  ///< velocity (m/s)
  double r = 0.0;                   ///< heading rate (rad/s)
  double s = 0.0;                   ///< arc length along the nominal path (m)
  double z = 0.0;                   ///< depth, NED z (m, positive down; 6-DOF only)
  double z_rate = 0.0;              ///< depth rate (m/s; 6-DOF only)
};

/// Message carried by the acoustic channel. The only content the control law
/// needs is the leader's formation-scale command (eq. 29–30).
struct AcousticMessage {
  int from = 0;
  double sent_s = 0.0;
  double formation_scale = 1.0;  ///< target scale of the formation offsets, (0, 1]
};

struct Measurement {
  std::uint64_t step = 0;
  double t_s = 0.0;  ///< run time of the sample (s)
  /// Time the own-state sensors took psi and nu (s, run clock); older than
  /// t_s when their link delays or loses samples.
  double own_stamp_s = 0.0;
  double psi = 0.0;                ///< own heading from the compass, NED (rad)
  Vector3d nu = Vector3d::Zero();  ///< own body velocity (u, v, r) from DVL/IMU
  /// 6-DOF only (zero in 3 DOF): own depth from the pressure sensor, NED z
  /// (m, positive down), and its rate, the NED vertical velocity (m/s).
  double depth = 0.0;
  double depth_rate = 0.0;

  int n_neighbours = 0;
  std::array<NeighbourObservation, kMaxNeighbours> neighbours{};

  int n_obstacles = 0;
  std::array<ObstacleObservation, kMaxObstacles> obstacles{};

  PassageObservation passage;

  bool has_fix = false;             ///< positioning sensor present (leader)
  Vector3d eta = Vector3d::Zero();  ///< absolute pose when has_fix
  bool has_reference = false;
  ReferenceState reference;  ///< nominal reference when has_reference

  int n_acoustic = 0;
  std::array<AcousticMessage, kMaxAcoustic> acoustic{};

  /// Vehicles the acoustic network reports lost (their modem went silent):
  /// a drone drops them from e_i (they stay obstacles) and, when the leader
  /// is among them, the leader's successor takes over the reference.
  int n_lost = 0;
  std::array<int, kMaxLost> lost{};
};

}  // namespace shoal
