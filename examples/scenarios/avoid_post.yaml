# A target that the outline leads away from. As task (a), with the target beyond a wooden post
# (4 cm thick, its top 2 cm below the elbow's lowest way) that stands between the forearm and the
# target: the shoulder from 55 to -20 degrees, the elbow from 0 to 40, the target's forearm on the
# post's far side. The forearm meets the post's top corner and follows it, the way the target's
# rate leaves the post; that way turns the arm up and off, further from the target. Once the
# desired angles have come 20 degrees further from the target than the nearest they came, the
# tracker holds there (led_away) at the set force: summary.json says status: blocked,
# target_blocked_by: contour_leads_away.
arm: tsetserukou
task: tactile_avoidance
duration_s: 24.0
seed: 0
objects:
  - name: post
    shape: box
    size_m: [0.04, 0.10, 0.36]
    position_m: [0.12, 0.0, -0.52]
    material: wood
avoidance:
  start_angles_deg: [55, 0, 0, 0]
  target_angles_deg: [-20, 0, 0, 40]
  approach_speed_deg_per_s: 6.0
  speed_deg_per_s: 12.0
  force_setpoint_n: 2.0
