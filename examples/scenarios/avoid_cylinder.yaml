# Seed 000 section IV, task (a): the arm reaches for a target (joint angles) in its vertical
# plane; a wooden log lies across the forearm's path. The forearm meets it, backs off, probes its
# stiffness with the elbow, softens (wood is dangerous), rolls over the log at 2 N until the
# target is free, and reaches it; the forearm's successive lines trace the log's outline.
arm: tsetserukou
task: tactile_avoidance
duration_s: 24.0
seed: 0
objects:
  - name: log
    shape: cylinder
    size_m: [0.09, 0.10]               # radius, length (along y, across the forearm)
    position_m: [0.26, 0.0, -0.37]
    rpy_deg: [90, 0, 0]
    material: wood
avoidance:
  start_angles_deg: [55, 0, 0, 0]
  target_angles_deg: [10, 0, 0, 100]
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
