# Built to collide across the sensing graph: five drones in a wedge, and
# drones 4 and 5 (the rear pair, 20 m apart in the formation) start in each
# other's slots, so they must cross the formation's axis head on. Neither
# senses the other: each keeps formation with drones 2 and 3 only. Collision
# avoidance acts on every vehicle a drone sees, graph neighbour or not (the
# camera reports all of them), so the two still keep clear of each other.
# The same as crossing-5.yaml without the avoidance term.
name: crossing-5-no-ca
seed: 1
duration_s: 200
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}
model: bluerov1-3dof
vehicles:
  - {id: 1, leader: true, initial: [2, 0, 0], offset: [0, 0]}
  - {id: 2, initial: [-5, 6, 0], offset: [-6, 5]}
  - {id: 3, initial: [-7, -4, 0], offset: [-6, -5]}
  - {id: 4, initial: [-13, -10, 0], offset: [-12, 10]}
  - {id: 5, initial: [-11, 10, 0], offset: [-12, -10]}
graph:
  reference: [1]
  senses:
    2: [1, 3]
    3: [1, 2]
    4: [2, 3]
    5: [3, 2]
reference: {waypoints: [[0, 0], [30, 0]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: false, d_in: 4, d_out: 7, sigma: 3, gain: 300}
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
