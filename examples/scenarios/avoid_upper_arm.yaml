# The first contact on the upper arm. As task (a), with a thin wooden log (5 cm across) lying on
# the upper arm's path, 0.2 m from the shoulder at 31 degrees, between its start (55 degrees) and
# its target (10 degrees), clear of both poses, rather than across the forearm's path. The
# shoulder feels it and the elbow does not, so the tracker knows the upper arm touched
# (on_upper_arm), turns the shoulder off it and holds: in the arm's plane the shoulder alone
# carries the upper arm, and there is no way round the log to the target. summary.json says
# status: blocked, target_blocked_by: upper_arm.
arm: tsetserukou
task: tactile_avoidance
duration_s: 12.0
seed: 0
objects:
  - name: log
    shape: cylinder
    size_m: [0.025, 0.10]
    position_m: [0.103, 0.0, -0.171]
    rpy_deg: [90, 0, 0]
    material: wood
avoidance:
  start_angles_deg: [55, 0, 0, 0]
  target_angles_deg: [10, 0, 0, 100]
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
