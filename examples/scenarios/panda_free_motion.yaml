# Touch on any arm, and no touch: the Franka Panda (pip install "tactile-drake[panda]") moves
# freely for 30 s, each joint swinging 10-20 degrees about the hold pose at up to 1 rad/s, its
# observer's model 5 % off (each link's mass and centre of mass, alternately over and under).
# Nothing touches it: the observer must raise no flag. Its threshold allows for the model's error
# of the whole inverse dynamics in motion, not of the arm's weight alone.
arm: panda
task: contact_isolation
duration_s: 30.0
seed: 0
sensor:                                # Franka-like joint-torque sensors (estimates): full scale
  nonlinearity_fraction_of_full_scale: 0.001   # the rated joint torques (87 / 12 N m)
  noise_fraction_of_full_scale: 0.0005
  quantization_bits: 16
  calibration_curve: false
isolation:
  hold_pose_deg: [0.0, -23.0, 0.0, -115.0, 0.0, 97.0, 46.0]
  motion_amplitude_deg: [20.0, 10.0, 20.0, 20.0, 20.0, 20.0, 20.0]   # joint 2 less: its axis stays clear of lining joints 1 and 3 up
  motion_period_s: [2.2, 2.6, 2.3, 2.5, 2.2, 2.4, 2.2]   # peak rates 2 pi A / P: 0.42-1.0 rad/s
  model_mass_error: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05]
  model_com_error: [-0.05, 0.05, -0.05, 0.05, -0.05, 0.05, -0.05]
  pushes: []
