# Pham et al. 2020, section 4: three BlueROV-1 reach a triangle of side 10 m
# from the paper's initial states and track the reference, with the
# collision-avoidance term off (Figure 5a).
name: paper-formation
seed: 1
duration_s: 220
clock: lockstep
rates: {control_hz: 100, camera_hz: 20, integrati