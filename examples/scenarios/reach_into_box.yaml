# Seed 000 section IV, task (d), a cramped case from the seed's list (its case 2): the target
# lies inside an open box, below the rim of its far wall. The joint-space path to it runs the
# forearm into that wall's top. The forearm backs off, probes the wall's stiffness, slides over
# its top at 2 N and down into the box, and reaches the target between the walls; the near wall
# and the floor stay untouched. The target is a tip position (planar inverse kinematics).
arm: tsetserukou
task: tactile_avoidance
duration_s: 24.0
seed: 0
objects:
  - name: far_wall
    shape: box
    size_m: [0.03, 0.10, 0.23]         # thickness (x), depth (y), height (z)
    position_m: [0.325, 0.0, -0.415]   # its top at z = -0.30
    rpy_deg: [0, 0, 0]
    material: wood
  - name: near_wall
    shape: box
    size_m: [0.03, 0.10, 0.11]         # its top at z = -0.42
    position_m: [0.085, 0.0, -0.475]
    rpy_deg: [0, 0, 0]
    material: wood
  - name: floor
    shape: box
    size_m: [0.27, 0.10, 0.02]
    position_m: [0.205, 0.0, -0.54]
    rpy_deg: [0, 0, 0]
    material: wood
avoidance:
  start_angles_deg: [70, 0, 0, 0]
  target_tip_m: [0.22, 0.0, -0.42]     # inside the box, 8 cm below the far wall's top
  elbow_sign: 1
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
