# Seed 000 section IV, task (b): as (a), with a wooden box standing on one edge (turned 45
# degrees about y) in the forearm's path. The forearm pivots on its top vertex: the successive
# forearm lines meet in one point there, which locates the vertex (seed III-C).
arm: tsetserukou
task: tactile_avoidance
duration_s: 24.0
seed: 0
objects:
  - name: box
    shape: box
    size_m: [0.12, 0.10, 0.12]
    position_m: [0.26, 0.0, -0.365]
    rpy_deg: [0, 45, 0]
    material: wood
avoidance:
  start_angles_deg: [55, 0, 0, 0]
  target_angles_deg: [10, 0, 0, 100]
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
