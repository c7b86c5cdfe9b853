# The stiffness probe out of the arm's vertical plane: joint 2 holds the upper arm 20 degrees to
# the side, so the elbow swings the forearm through a tilted plane, and a wooden post beside the
# vertical plane (its axis across that tilted plane) meets it 0.12 m from the elbow, 2 mm below
# the forearm at 30 degrees, as in stiffness_probe_wood.yaml. The contact estimator locates the
# contact in 3-D from all four joints' torques, and measures the post's stiffness.
arm: tsetserukou
task: stiffness_probe
duration_s: 8.0
seed: 0
objects:
  - name: post
    shape: cylinder
    size_m: [0.04, 0.10]               # radius, length (across the forearm's plane of motion)
    position_m: [0.2084, 0.1532, -0.3657]
    rpy_deg: [-70, -30, 0]
    material: wood
probe:
  start_angles_deg: [30, 20, 0, 36]
  velocity_deg_per_s: [0, 0, 0, -3]
  safety_torque_nm: 2.5
