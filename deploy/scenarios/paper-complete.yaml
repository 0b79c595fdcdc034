# The complete mission of Pham et al. 2020 (section 4, Figure 6): three
# BlueROV-1 converge to a triangle of side 10 m, track the reference, detour
# around the obstacle at (15, 9) (Algorithm 1) and shrink to h - delta = 6 m
# to cross a narrow area (h = 8 m, delta = 2 m, eq. 30), then recover.
name: paper-complete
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
obstacles: [{center: [15, 9], radius: 0.25}]
obstacle_avoidance: {enabled: true, r_in: 12, clearance: 3.3, ramp_length: 6}
passages: [{start: [23, 12], end: [29, 12], width: 8, delta: 2}]
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
