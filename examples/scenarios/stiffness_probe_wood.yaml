# Seed 000 Fig. 3: in the arm's vertical plane the elbow turns at constant velocity and the
# forearm meets a wooden post lying across its path (a cylinder, so the contact is a point); the
# contact estimator locates the contact and measures the post's stiffness. The elbow is bent
# (the upper arm 30 degrees forward), so that the shoulder and elbow torques of a push on the
# forearm differ and locate it.
arm: tsetserukou
task: stiffness_probe
duration_s: 8.0
seed: 0
objects:
  - name: post
    shape: cylinder
    size_m: [0.04, 0.10]               # radius, length (along y, across the forearm)
    position_m: [0.2219, 0.0, -0.3891] # 0.12 m from the elbow, 2 mm below the forearm at 30 deg
    rpy_deg: [90, 0, 0]
    material: wood
probe:
  start_angles_deg: [30, 0, 0, 36]
  velocity_deg_per_s: [0, 0, 0, -3]
  safety_torque_nm: 2.5
