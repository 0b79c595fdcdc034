# Ten drones in a wedge (a V pointing along the track) following a straight
# reference north for 24 m: the leader at the apex, four drones on each arm
# 6 m back and 5 m out from the one ahead (7.8 m apart, beyond the avoidance
# term's d_out), one drone trailing on the axis. Each drone senses the one
# ahead on its arm and the one beside it on the other arm, so the sensing graph
# reaches the leader from everywhere without every drone seeing the leader.
# The swarm size shoal's compose generator and launcher are tried with.
name: wedge-10
seed: 1
duration_s: 120
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integration_step_s: 0.001, acoustic_hz: 2}
model: bluerov1-3dof
vehicles:
  - {id: 1, leader: true, initial: [2, 1, 0], offset: [0, 0]}
  - {id: 2, initial: [-5, 6, 0], offset: [-6, 5]}
  - {id: 3, initial: [-7, -4, 0], offset: [-6, -5]}
  - {id: 4, initial: [-11, 11, 0], offset: [-12, 10]}
  - {id: 5, initial: [-13, -9, 0], offset: [-12, -10]}
  - {id: 6, initial: [-17, 16, 0], offset: [-18, 15]}
  - {id: 7, initial: [-19, -14, 0], offset: [-18, -15]}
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
    6: [4, 7]
    7: [5, 6]
    8: [6, 9]
    9: [7, 8]
    10: [8, 9]
reference: {waypoints: [[0, 0], [24, 0]], speed_mps: 0.2, corner_radius_m: 2}
controller: {q_diag: [1, 1, 1, 1, 1, 1], neurons: 10, basis: gaussian, kappa: 2}
collision_avoidance: {enabled: true, d_in: 4, d_out: 7, sigma: 3, gain: 300}
disturbance: {paper_eq33: true, current: [0, 0]}
sensors:
  camera: {range_m: 40, fov_deg: 360, noise_pos_m: 0.0, noise_psi_rad: 0.0, noise_vel_mps: 0.0}
