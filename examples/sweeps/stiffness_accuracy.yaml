# The stiffness probe's estimator (seed 000 III-B) over 50 posts: a custom stiffness drawn
# log-uniform over 300-9000 N/m, the contact anywhere from 0.06 to 0.20 m from the elbow along
# the forearm, and the sensors' noise seed. The post is stiffness_probe_wood.yaml's: the segment
# below is where its centre lies for a contact 0.06 m and 0.20 m from the elbow, 2 mm off the
# forearm at the contact pose (tests/test_stiffness_probe.py's post_position_m), so a draw on it
# is a contact point uniform along the forearm.
#   tactile-drake sweep examples/sweeps/stiffness_accuracy.yaml --out out/sweeps/stiffness_accuracy
#   tactile-drake sweep-report out/sweeps/stiffness_accuracy
base: ../scenarios/stiffness_probe_wood.yaml
set:
  # The run ends a settle time after the estimate; this bounds the slowest (nearest the elbow,
  # where the contact moves slowest at the same 3 deg/s).
  duration_s: 14.0
  objects.0.material: {stiffness_n_per_m: 1000.0}
  # The arm's k_r as modelled: the aluminium calibration of this arm gives 1.00-1.01, and
  # skipping it halves each run.
  probe.arm_stiffness_scale: 1.0
random:
  count: 50
  seed: 2026
  fields:
    objects.0.material.stiffness_n_per_m: {log_uniform: [300.0, 9000.0]}
    objects.0.position_m: {segment: [[0.169962, 0.0, -0.359094], [0.291205, 0.0, -0.429094]]}
    seed: {integers: [0, 9999]}
success:
  # The estimate within 15 % of the truth, the class right, the contact point within 5 mm.
  stiffness_relative_error_abs: {at_most: 0.15}
  classification_correct: {equals: true}
  contact_point_error_m: {at_most: 0.005}
