# Seed 000 section IV, task (c), Fig. 8: the forearm's rounded tip slides along a table top.
# The joint-space path to the target (a tip position 4 mm above the table, at its far side)
# dips below the table's surface: the tip touches down, the elbow probes the table's stiffness,
# and the tip slides along the top at 2 N until the target's path leaves the table. The contact
# points are the tip's surface points, which trace the table top.
arm: tsetserukou
task: tactile_avoidance
duration_s: 24.0
seed: 0
objects:
  - name: table
    shape: table
    size_m: [0.45, 0.20, 0.04]          # x along the slide, y across it, z thickness
    position_m: [0.225, 0.0, -0.43]     # its top at z = -0.41
    rpy_deg: [0, 0, 0]
    material: wood
avoidance:
  start_angles_deg: [-43, 0, 0, 115]    # the forearm hanging over the table's near side
  target_tip_m: [0.36, 0.0, -0.376]     # the tip's centre, 4 mm above the top at its far side
  elbow_sign: 1
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
