# Touch on any arm: the Franka Panda of the example-robot-data package (pip install
# "tactile-drake[panda]"), from its own URDF, holds a pose while three rubber spheres push it in
# turn: on link 3, on link 4 and on the hand. Its joint-torque sensors and a
# momentum observer detect each contact and name the touched link.
arm: panda
task: contact_isolation
duration_s: 5.2
seed: 0
sensor:                                # Franka-like joint-torque sensors (estimates): full scale
  nonlinearity_fraction_of_full_scale: 0.001   # the rated joint torques (87 / 12 N m)
  noise_fraction_of_full_scale: 0.0005
  quantization_bits: 16
  calibration_curve: false
isolation:
  hold_pose_deg: [0.0, -23.0, 0.0, -115.0, 0.0, 97.0, 46.0]
  pushes:                              # about 15 N each: 3 cm past the surface, 500 N/m
    - link: panda_link3                # from behind, along +x
      point_m: [0.0, 0.05, 0.0]
      direction: [1.0, 0.0, 0.0]
      start_s: 0.5
      duration_s: 1.2
      press_m: 0.03
    - link: panda_link4                # from the front, along -x
      point_m: [0.05, 0.0, 0.0]
      direction: [-1.0, 0.0, 0.0]
      start_s: 2.0
      duration_s: 1.2
      press_m: 0.03
    - link: panda_hand                 # from behind, along +x
      point_m: [0.0, 0.05, 0.0]
      direction: [1.0, 0.0, 0.0]
      start_s: 3.5
      duration_s: 1.2
      press_m: 0.03
