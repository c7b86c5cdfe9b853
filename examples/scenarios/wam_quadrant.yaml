# Seed 001 Fig. 3b: a quarter ellipse (0.20 m along x, 0.12 m up) closed by its radii, from the
# corner (0.5, 0, -0.35) m, its speed peaking at 0.1 pi m/s as the seed's (on the arc; the lines at
# 0.25 m/s); the velocity jumps at the three corners.
arm: wam
task: minimum_impedance
duration_s: 8.5
minimum_impedance:
  experiment: quadrant
  stiffness_n_per_m: 5.0
  damping_n_s_per_m: 1.5
