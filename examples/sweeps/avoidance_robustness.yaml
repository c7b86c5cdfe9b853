# How often whole-arm tactile avoidance works, and where it breaks: seed 000 section IV's tasks
# (a) and (b), the arm reaching past a log (avoid_cylinder.yaml) and past a box on its edge
# (avoid_box.yaml), over 20 random draws each (40 runs) of the obstacle's place in the arm's
# plane, its size there (the log's radius, the box's side along x) and its stiffness from softer
# than sponge to aluminium. The shipped scenes sit in the middle of the ranges.
#   tactile-drake sweep examples/sweeps/avoidance_robustness.yaml --out out/sweeps/avoidance_robustness
#   tactile-drake sweep-report out/sweeps/avoidance_robustness
base: ../scenarios/avoid_cylinder.yaml
set:
  objects.0.material: {stiffness_n_per_m: 8562.9}
points:
  - objects.0.name: log
    objects.0.shape: cylinder
    objects.0.size_m: [0.09, 0.10]          # radius, length across the forearm
    objects.0.position_m: [0.26, 0.0, -0.37]
    objects.0.rpy_deg: [90, 0, 0]
  - objects.0.name: box
    objects.0.shape: box
    objects.0.size_m: [0.12, 0.10, 0.12]    # standing on one edge, turned 45 degrees about y
    objects.0.position_m: [0.26, 0.0, -0.365]
    objects.0.rpy_deg: [0, 45, 0]
random:
  count: 20
  seed: 18
  fields:
    objects.0.position_m.0: {uniform: [0.235, 0.285]}
    objects.0.position_m.2: {uniform: [-0.385, -0.35]}
    objects.0.size_m.0: {uniform: [0.07, 0.12]}
    objects.0.material.stiffness_n_per_m: {log_uniform: [250.0, 2000000.0]}
# Success (tactile_avoidance.avoidance_success): the target reached after touching, with the
# fitted contour and the raw contact points within 5 mm of the surface, or the target blocked by
# the upper arm with the arm holding off at no more than the set force and 1 N; and the force
# never over 10 N. A run that never touched the obstacle has no success value: its report row
# says "untouched" (avoidance_outcome).
success:
  avoidance_success: {equals: true}
  max_contact_force_n: {below: 10.0}
