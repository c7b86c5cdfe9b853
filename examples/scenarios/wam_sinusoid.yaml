# Seed 001 Fig. 3a: the WAM's tip follows x(t) = 0.6 + 0.2 sin(pi t / 4) m (y = 0, z = -0.25 m)
# under minimum impedance control at K = 5 N/m, B = 1.5 N s/m, on its identified model. The run
# starts at rest at t = -2 s; the RMS error is taken over one period after t = 8 s (run time
# 10-18 s).
arm: wam
task: minimum_impedance
duration_s: 18.0
minimum_impedance:
  experiment: sinusoid
  controller: minimum_impedance
  stiffness_n_per_m: 5.0
  damping_n_s_per_m: 1.5
