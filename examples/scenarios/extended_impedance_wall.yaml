# Seed 002 (Oh, Chung and Youm), section 5: the planar 3-link direct-drive arm follows one turn of
# a circle (centre (0.45, 0) m, radius 0.25 m, from (0.2, 0) m, counterclockwise, fifth-order
# time scaling over 6 s) that crosses a wall at x = 0.65 m (K_e = 200 000 N/m, no friction or
# dissipation), then moves to (0.70, 0) m and dwells there; the IDIC (W = H) at 250 Hz, the
# plant stepping 100 times faster.
arm: planar3
task: extended_impedance
duration_s: 9.0
seed: 0
plant_config:                          # the planar arm's defaults, written out
  time_step: 0.00004                   # s
  contact_model: point                 # the seed's linear spring; hydroelastic: a compliant wall
  discrete_contact_approximation: lagged
extended_impedance:
  controller: idic
  weighting: inertia
  contact_stiffness_n_per_m: 200000.0
  wall_x_m: 0.65
  control_period_s: 0.004
  alpha: 0.8
  damping_n_s_per_m: 60.0
  stiffness_n_per_m: 900.0
  kappa: 100.0
  beta_n_per_s: 20.0
  circle_center_m: [0.45, 0.0]
  circle_radius_m: 0.25
  start_angle_deg: 180.0
  direction: counterclockwise
  turn_duration_s: 6.0
  move_duration_s: 1.5
  dwell_point_m: [0.70, 0.0]
  dwell_average_s: 1.0
  initial_guess_deg: [0.0, 120.0, 90.0]
