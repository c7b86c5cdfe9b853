# Seed 001 Figs. 5-6: the probe's cap goes 10 cm down from (0.55, 0, -0.20) m, back up, then
# 6.67 mm out, over a wooden block whose top (z = -0.25 m) the path passes by 8 cm. The
# controller knows nothing of the block.
arm: wam
task: minimum_impedance
duration_s: 4.0
objects:
  - name: wooden_block
    shape: box
    size_m: [0.20, 0.20, 0.10]
    position_m: [0.60, 0.0, -0.30]
    material: wood
minimum_impedance:
  experiment: probing
  stiffness_n_per_m: 25.0
  damping_n_s_per_m: 1.5
  probe_down_s: 1.5
