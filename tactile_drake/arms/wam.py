"""A WAM-like arm (seed 001, Desai and Howe): base yaw, shoulder pitch, shoulder roll, elbow;
rigid, backdrivable joints with viscous and Coulomb friction; the probe's hemispherical cap at
the tip. The seed uses it as a 3-DOF arm, the shoulder roll held by a stiff PD.

How the inertias were chosen (models/wam/wam_arm.sdf has the numbers). The seed identifies
Psi = [I_z1, I_x2, I_z2 + m2 r2^2, I_y2 + m2 r2^2, m2 r2, m3 r3, I_x3, I_y3 + m3 r3^2,
I_z3 + m3 r3^2, V1, V2, V3] and weighs m3 = 2.7069 kg. A body needs a centre of mass (here r on
the link's x) and a central inertia that meets the triangle inequality.
- Upper arm: any r2 <= 0.2125 m makes the seed's four values a valid body; r2 = 0.15 m gives
  m2 = 5.2353 kg and the central inertia diag(0.3331, 0.1236, 0.3077) kg m^2.
- Forearm: m3 r3 = 0.3798 fixes r3 = 0.14031 m and m3 r3^2 = 0.05329; the seed's I_y3 + m3 r3^2
  and I_z3 + m3 r3^2 then give I_y3 = 0.04891 and I_z3 = 0.05251, and the triangle inequality
  asks I_x3 <= I_y3 + I_z3 = 0.1014. The seed's I_x3 = 0.1939 is no body; I_x3 = 0.0500 is about
  the middle of what is allowed (at the bound the forearm would be a flat disk across its own
  axis, and its base parameter I_y3 + m3 r3^2 - I_x3 a vanishing 0.0008).
- Base link: I_z1 = 0.0917, the seed's.
Only ten combinations of these reach the joint torques (`tactile_drake.control.wam_dynamics`).
"""

import numpy as np

from tactile_drake.arms.description import ArmDescription

WAM = ArmDescription(
    name="wam",
    model_url="package://tactile_drake/wam/wam_arm.sdf",
    base_frame="wam_base",
    joint_names=("base_yaw", "shoulder_pitch", "shoulder_roll", "elbow"),
    joint_labels=("joint 1 (base yaw)", "joint 2 (shoulder pitch)", "shoulder roll (locked)", "joint 3 (elbow)"),
    elastic=None,
    contact_links=("wam_probe_cap",),  # the only collision geometry: the cap, welded to the forearm
    sensors=(),  # the seed's force/torque sensor (hardware.probe_force_sensor) only scores; the controller senses nothing
)

# The seed's three controlled joints (its q = [theta1, theta2, theta3]), as indices of
# WAM.joint_names; the shoulder roll is held by a stiff PD.
ACTIVE_JOINTS = np.array([0, 1, 3])
ROLL_JOINT = 2

UPPER_ARM_LENGTH_M = 0.55  # l2, shoulder to elbow
FOREARM_LENGTH_M = 0.35  # l3, elbow to the centre of the probe's cap
CAP_RADIUS_M = 0.03
FOREARM_MASS_KG = 2.7069  # m3, weighed (the seed)

# Friction in the plant (the seed's identified values): viscous V is the model's joint damping,
# Coulomb S is applied with stiction by hardware/joint_stiction.py. Per active joint.
VISCOUS_FRICTION_NM_S_PER_RAD = np.array([1.1643, 1.9823, 1.0211])
COULOMB_FRICTION_NM = np.array([1.0233, 1.4985, 0.5837])
