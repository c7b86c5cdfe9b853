# How tactile avoidance meets an obstacle under its upper arm (seed 000 section IV, the case of
# avoid_upper_arm.yaml): in the arm's plane the shoulder alone carries the upper arm, so there is
# no way round; the arm must tell the upper arm from the forearm by its torques, turn off the
# object and hold, reporting the target blocked. 20 random draws of a log's place on the upper
# arm's path between the start and the target (x 8.5-12 cm, z -19 to -15.5 cm from the shoulder),
# its radius (2-3 cm) and its stiffness
# from softer than sponge to aluminium. A log in the arm at the start or at the target is refused
# before the run and counted apart; one the upper arm passes clear of is met by the forearm, or
# by nothing (avoidance_outcome says which).
#   tactile-drake sweep examples/sweeps/avoidance_upper_arm.yaml --out out/sweeps/avoidance_upper_arm
#   tactile-drake sweep-report out/sweeps/avoidance_upper_arm
base: ../scenarios/avoid_upper_arm.yaml
set:
  duration_s: 24.0
  objects.0.material: {stiffness_n_per_m: 8562.9}
random:
  count: 20
  seed: 24
  fields:
    objects.0.position_m.0: {uniform: [0.085, 0.12]}
    objects.0.position_m.2: {uniform: [-0.19, -0.155]}
    objects.0.size_m.0: {uniform: [0.02, 0.03]}
    objects.0.material.stiffness_n_per_m: {log_uniform: [250.0, 2000000.0]}
success:
  avoidance_success: {equals: true}
  max_contact_force_n: {below: 10.0}
