# Built to collide: drones 2 and 3 start in each other's formation slots
# (slightly staggered along the track) and must cross to reach their own.
# The paper's 2 m near-collision does not follow from its stated initial
# states (docs/paper.md, "Readings"); this scenario demonstrates the avoidance term instead.
# crossing-no-ca.yaml is the same without the term.
name: crossing-no-ca
seed: 1
duration_s: 90
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}
model: bluerov1-3dof
vehicles:
  - {id: 1, leader: true, initial: [8.660254037844386, 6, 1.5707963267948966], offset: [8.660254037844386, 0]}
  - {id: 2, initial: [0.5, 1, 1.5707963267948966], offset: [0, 5]}
  - {id: 3, initial: [-0.5, 11, 1.5707963267948966], offset: [0, -5]}
graph:
  reference: [1]
  senses: {2: [1, 3], 3: [1, 2]}
reference: {waypoints: [[0, 6], [0, 12], [30, 12], [30, 6]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: false, d_in: 4, d_out: 7, sigma: 3, gain: 300}
disturbance: {paper_eq33: true, current: [0, 0]}
