# Pham et al. 2020, section 4: as paper-formation.yaml, with the
# collision-avoidance term on (Figure 5b: D_out = 7 m, d_in = 4 m, sigma = 3).
name: paper-formation-ca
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
passages: []
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
seed: 1
channel: {camera: {delay_s: 0.0, loss: 0.0, burst_length: 0.0}, own_state: {delay_s: 0.01}}
onboard: {neighbour_prediction: constant_velocity, own_state_prediction: none}
faults: {stale_after_periods: 4}
