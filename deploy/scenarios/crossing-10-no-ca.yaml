# Built to collide across the sensing graph: the ten-drone wedge of
# wedge-10.yaml in which drones 6 and 7 (the third pair, 30 m apart across
# the axis) start on each other's arm and must cross head on, between the
# pair ahead and the pair behind. Neither senses the other: each keeps
# formation with drones 4 and 5 (wedge-10 has them sense each other).
# Collision avoidance acts on every vehicle a drone sees, graph neighbour or
# not, so the crossing drones keep clear of each other and of those they pass.
# The same as crossing-10.yaml without the avoidance term.
name: crossing-10-no-ca
seed: 1
duration_s: 300
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}
model: bluerov1-3dof
vehicles:
  - {id: 1, leader: true, initial: [2, 1, 0], offset: [0, 0]}
  - {id: 2, initial: [-5, 6, 0], offset: [-6, 5]}
  - {id: 3, initial: [-7, -4, 0], offset: [-6, -5]}
  - {id: 4, initial: [-11, 11, 0], offset: [-12, 10]}
  - {id: 5, initial: [-13, -9, 0], offset: [-12, -10]}
  - {id: 6, initial: [-19, -14, 0], offset: [-18, 15]}
  - {id: 7, initial: [-17, 16, 0], offset: [-18, -15]}
  - {id: 8, initial: [-23, 21, 0], offset: [-24, 20]}
  - {id: 9, initial: [-25, -19, 0], offset: [-24, -20]}
  - {id: 10, initial: [-29, 2, 0], offset: [-30, 0]}
graph:
  reference: [1]
  senses:
    2: [1, 3]
    3: [1, 2]
    4: [2, 5]
    5: [3, 4]
    6: [4, 5]
    7: [5, 4]
    8: [6, 9]
    9: [7, 8]
    10: [8, 9]
reference: {waypoints: [[0, 0], [24, 0]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: false, d_in: 4, d_out: 7, sigma: 3, gain: 300}
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
