"""The 4-DOF humanoid arm of Tsetserukou, Kawakami and Tachi (seed 000): elastic joints with a
torque sensor each, a forearm that touches along its side and its rounded tip.

Spring stiffness of the Tsetserukou arm (seed 000). The seed measures the arm's own stiffness at a
forearm contact 0.175 m from the elbow as k_r = 3468.6 N/m, from the elbow joint's angle and torque
(eq. 4 with P_C = 0.175 m; r cos(phi) = P_C, so k_i = dtau / (P_C^2 dtheta)). A point on the forearm
at distance P_C from the elbow, pushed normal to the forearm, sees the elbow's joint stiffness as
k = k_joint / P_C^2; the motor encoders read the motor side, which the high-gain position loop holds,
so the deflection they see across a stiff contact is the spring member's own, and
k_joint = k_s4 = 3468.6 * 0.175^2 = 106 Nm/rad. All four spring members use the same
photo-interrupter over the same travel, so they are sized for one full-scale deflection,
4.5 Nm / 106 Nm/rad = 0.0425 rad, and their stiffnesses scale with their ranges:
k_s = (294, 247, 106, 106) Nm/rad for ranges (12.5, 10.5, 4.5, 4.5) Nm. With the shoulder's springs
in series too, the Cartesian stiffness at mid-forearm is 1.5-7 kN/m over the elbow's range (1.5 kN/m at 30 degrees, 5.4 at 90)
(`forearm_contact_stiffness_n_per_m`), of the order of the seed's k_r.
"""

import numpy as np

from tactile_drake.arms.description import JOINT_TORQUE, ArmDescription, ElasticJointParameters, MotorLoopGains

TSETSERUKOU_JOINTS = ElasticJointParameters(
    joint_names=("j1", "j2", "j3", "j4"),
    spring_stiffness_nm_per_rad=np.array([294.0, 247.0, 106.0, 106.0]),
    spring_damping_nm_s_per_rad=np.array([0.10, 0.10, 0.05, 0.05]),
    sensor_full_scale_nm=np.array([12.5, 10.5, 4.5, 4.5]),
    coulomb_friction_nm=np.array([0.30, 0.30, 0.15, 0.15]),
    friction_velocity_rad_per_s=0.05,
    motor_torque_limit_nm=np.array([30.0, 30.0, 15.0, 15.0]),
    # 500-line quadrature encoder (2000 counts per turn) behind a 100:1 harmonic drive.
    motor_encoder_resolution_rad=2.0 * np.pi / (2000 * 100),
    link_encoder_resolution_rad=None,
    upper_arm_length_m=0.308,
    forearm_length_m=0.241,
    forearm_radius_m=0.030,
)

# The motor position loop behind each spring (collocated on the motor encoder), and the press
# controller's force loop.
TSETSERUKOU_GAINS = MotorLoopGains(
    motor_stiffness_nm_per_rad=np.array([600.0, 600.0, 300.0, 300.0]),
    motor_damping_nm_s_per_rad=np.array([4.8, 4.8, 1.7, 1.7]),
)

# The joints the planar tasks move, which swing the arm in its x-z plane: joint 1 (the shoulder
# roll) and joint 4 (the elbow).
SHOULDER, ELBOW = 0, 3

TSETSERUKOU = ArmDescription(
    name="tsetserukou",
    model_url="package://tactile_drake/tsetserukou/tsetserukou_arm.sdf",
    base_frame="shoulder_base",
    joint_names=TSETSERUKOU_JOINTS.joint_names,
    joint_labels=("joint 1 (shoulder roll)", "joint 2", "joint 3", "joint 4 (elbow)"),
    elastic=TSETSERUKOU_JOINTS,
    contact_links=("upper_arm", "forearm"),
    sensors=(JOINT_TORQUE,),
    default_gains=TSETSERUKOU_GAINS,
    pressing_joint=ELBOW,
)


def forearm_contact_stiffness_n_per_m(link_angles_rad, distance_from_elbow_m, params=TSETSERUKOU_JOINTS):
    """Cartesian stiffness, for a force normal to the forearm in the arm's x-z plane (joints 1
    and 4 moving, 2 and 3 at zero), of the springs of joints 1 and 4 in series at a point on the
    forearm `distance_from_elbow_m` from the elbow. Motor sides are held by the position loop.

    The lever arm of a force normal to the forearm about the elbow is d; about the shoulder it is
    d + L1 cos(theta_4) (the elbow's projection on the forearm's direction).
    """
    d = distance_from_elbow_m
    lever_1 = d + params.upper_arm_length_m * np.cos(link_angles_rad[ELBOW])
    k = params.spring_stiffness_nm_per_rad
    compliance = lever_1**2 / k[SHOULDER] + d**2 / k[ELBOW]
    return 1.0 / compliance
