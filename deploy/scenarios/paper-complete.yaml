# The complete mission: the paper's experiments in one run - the triangle
# forms from the paper's initial states, detours around the obstacle at (15, 9)
# (Algorithm 1), shrinks to h - delta = 6 m through a narrow area (h = 8 m,
# delta = 2 m) and recovers. On the paper's own path the two cannot be combined:
# the detour keeps the formation 5.6 m east of the path until the reference is
# at x = 23 m and the leader, 8.66 m ahead, would hit the walls of a narrow area
# placed anywhere on the 30 m leg. Here that leg is 45 m long and the narrow area
# lies at x = 31..40 m; everything else is the paper's.
name: paper-complete
seed: 1
duration_s: 300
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
reference: {waypoints: [[0, 6], [0, 12], [45, 12], [45, 6]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: true, d_in: 4, d_out: 7, sigma: 3, gain: 300}
obstacles: [{center: [15, 9], radius: 0.25}]
obstacle_avoidance: {enabled: true, r_in: 12, clearance: 3.3, ramp_length: 6}
passages: [{start: [31, 12], end: [40, 12], width: 8, delta: 2}]
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
