# Seed 002's wall task (extended_impedance_wall.yaml) on the planar 4-link arm: two degrees of
# redundancy (r = 2) for the 2-D tip task, the same circle across the wall (x = 0.65 m,
# K_e = 200 000 N/m), the move to (0.70, 0) m and the dwell; the IDIC (W = H) at 250 Hz, with
# V an n x 2 null basis and Lambda_N 2 x 2, the plant stepping 100 times faster.
arm: planar4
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
  initial_guess_deg: [0.0, 100.0, 60.0, 60.0]
