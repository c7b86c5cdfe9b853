# How often whole-arm tactile avoidance works along a table top (seed 000 section IV, task (c),
# Fig. 8: table_top.yaml): the forearm's rounded tip touches down, probes the table and slides
# along its top to a tip target above its far side. 20 random draws of the table's height (its
# top from 15 mm above to 15 mm below the example's), the target's place along the top and its
# height above it, and the table's stiffness from softer than sponge to aluminium. A target the
# table's top covers is refused before the run (one line, exit 2) and counted apart.
#   tactile-drake sweep examples/sweeps/avoidance_table_top.yaml --out out/sweeps/avoidance_table_top
#   tactile-drake sweep-report out/sweeps/avoidance_table_top
base: ../scenarios/table_top.yaml
set:
  objects.0.material: {stiffness_n_per_m: 8562.9}
random:
  count: 20
  seed: 23
  fields:
    objects.0.position_m.2: {uniform: [-0.445, -0.415]}
    avoidance.target_tip_m.0: {uniform: [0.32, 0.38]}
    avoidance.target_tip_m.2: {uniform: [-0.39, -0.36]}
    objects.0.material.stiffness_n_per_m: {log_uniform: [250.0, 2000000.0]}
# As avoidance_robustness.yaml's: reached after touching with the contour and the raw points
# within 5 mm of the surface, or blocked by the upper arm and holding off; never over 10 N.
success:
  avoidance_success: {equals: true}
  max_contact_force_n: {below: 10.0}
