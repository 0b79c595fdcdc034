# Pham et al. 2020, Figure 6: the complete simulation scenario of the paper -
# the triangle of side 10 m forms, tracks the reference and shrinks to
# h - delta = 6 m to cross a narrow area (h = 8 m, delta = 2 m, eq. 30), then
# recovers. Collision avoidance on. The paper shrinks over t = 120 -> 170 s
# without saying what triggers it; here the leader's passage sensor does,
# 4 m before the entrance (the leader is 8.66 m ahead of the reference), and
# the formation stays shrunk until its full-size tail is past the exit:
# about 52 -> 201 s.
name: paper-narrow-area
seed: 1
duration_s: 220
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}
model: bluerov1-3dof
vehicles:
  - {id: 1, leader: true, initial: [6, 0, 1.5707963267948966], offset: [8.660254037844386, 0]}
  - {id: 2, initial: [-6, 1, 0], offset: [0, 5]}
  - {id: 3, initial: [0, 3, 1.5707963267948966], offset: [0, -5]}
graph:
  reference: [1]
  senses: {2: [1, 3], 3: [1, 2]}
reference: {waypoints: [[0, 6], [0, 12], [30, 12], [30, 6]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: true, d_in: 4, d_out: 7, sigma: 3, gain: 300}
obstacles: []
obstacle_avoidance: {enabled: false}
passages: [{start: [18, 12], end: [28, 12], width: 8, delta: 2}]
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
