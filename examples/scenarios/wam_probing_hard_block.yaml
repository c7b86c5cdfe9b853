# Seed 001 Fig. 5 as the paper ran it: the acrylic cap strikes a hard wooden block (beech across
# its grain), read by the force sensor at the WAM's end through the seed's 100 Hz filter. The
# block carries the pair's effective modulus E* = 0.669 GPa (acrylic 3.1 GPa on beech 0.69 GPa:
# tactile_drake/runs/hard_block_study.py cites both); the arm's meshes are refined six times, so
# that the cap's is 1 mm against a contact patch 4.6 mm across at the strike's peak.
arm: wam
task: minimum_impedance
duration_s: 4.0
contact_resolution_scale: 0.1667
objects:
  - name: wooden_block
    shape: box
    size_m: [0.20, 0.20, 0.10]
    position_m: [0.60, 0.0, -0.30]
    material: {youngs_modulus_pa: 6.69e+8}
minimum_impedance:
  experiment: probing
  stiffness_n_per_m: 25.0
  damping_n_s_per_m: 1.5
  probe_down_s: 1.5
