# Stiffness by pressing, on the Franka Panda (pip install "tactile-drake[panda]"): three pushing
# bodies meet the arm in turn, on the hand, on link 6 and on link 5, each held in place by a
# position loop as stiff as a sponge, a rubber block and a wooden one (300, 3000 and 9000 N/m).
# The arm detects each contact, locates it, and presses 4 mm back along the link's normal there
# and out again; from the two levels it holds, its encoders and its torques, it measures how stiff
# each body is.
arm: panda
task: contact_isolation
duration_s: 7.0
seed: 0
sensor:                                # Franka-like joint-torque sensors (estimates): full scale
  nonlinearity_fraction_of_full_scale: 0.001   # the rated joint torques (87 / 12 N m)
  noise_fraction_of_full_scale: 0.0005
  quantization_bits: 16
  calibration_curve: false
isolation:
  hold_pose_deg: [0.0, -23.0, 0.0, -115.0, 0.0, 97.0, 46.0]
  press_back_m: 0.004
  pushes:
    - link: panda_link7
      point_m: [0.0, 0.0, 0.05]
      direction: [-0.98, -0.6, -0.41]
      start_s: 0.3
      duration_s: 2.0
      press_m: 0.03
      stiffness_n_per_m: 300.0
    - link: panda_link7
      point_m: [0.0, 0.0, 0.05]
      direction: [-0.22, 0.37, -0.42]
      start_s: 2.6
      duration_s: 2.0
      press_m: 0.004
      stiffness_n_per_m: 3000.0
    - link: panda_link7
      point_m: [0.0, 0.0, 0.05]
      direction: [-0.98, -0.6, -0.41]
      start_s: 4.9
      duration_s: 2.0
      press_m: 0.002
      stiffness_n_per_m: 9000.0
