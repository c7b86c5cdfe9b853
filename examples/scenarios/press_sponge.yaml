# The forearm comes down onto a sponge block and holds 3 N on it.
arm: tsetserukou
task: press
duration_s: 6.0
seed: 0
objects:
  - name: sponge_block
    shape: box
    size_m: [0.10, 0.10, 0.10]      # x along the forearm, y across it, z height
    position_m: [0.12, 0.0, -0.385]  # top face 5 mm below the horizontal forearm
    rpy_deg: [0, 0, 0]
    material: sponge
press:
  start_angles_deg: [0, 0, 0, 100]   # forearm pointing forward, 10 degrees above horizontal
  approach_velocity_deg_per_s: [0, 0, 0, -8]
  force_setpoint_n: 3.0
  contact_lever_m: 0.12              # the block's centre, 0.12 m from the elbow
