"""The planar 3-link direct-drive arm of seed 002 (Oh, Chung and Youm, section 5): rigid joints
about +z in the horizontal plane, a wrist force/torque sensor and a small tip sphere.

The seed's DDArm-II parameters are not given; `models/planar3/planar3_arm.sdf` states the
lengths and masses chosen and why (a heavy, direct-drive-like arm). The constants below are
those of the model file, for the task and the tests: the model file is the one source of the
dynamics, and `tests/test_redundancy.py` checks the plant's kinematics against these lengths.
"""

import numpy as np

from tactile_drake.arms.description import WRIST_FORCE_TORQUE, ArmDescription

# Joint to joint, and joint 3 to the tip point (the centre of the tip sphere), metres.
PLANAR3_LINK_LENGTHS_M = np.array([0.40, 0.35, 0.25])
# The tip sphere's radius and its centre's distance beyond the sensor frame, metres.
TIP_SPHERE_RADIUS_M = 0.01
SENSOR_TO_TIP_M = 0.015
# The bodies named in the model file.
TIP_BODY = "tip"  # below the sensor; its frame is the sensor frame
SENSOR_JOINT = "wrist_ft_sensor"  # the weld whose reaction the sensor measures
TIP_GEOMETRY = "sphere"

PLANAR3 = ArmDescription(
    name="planar3",
    model_url="package://tactile_drake/planar3/planar3_arm.sdf",
    base_frame="base",
    joint_names=("j1", "j2", "j3"),
    joint_labels=("joint 1", "joint 2", "joint 3"),
    elastic=None,
    contact_links=(TIP_BODY,),
    sensors=(WRIST_FORCE_TORQUE,),
    # The plant steps a hundred times per 4 ms control period; the seed's wall is a point
    # contact, and the lagged approximation makes it an exact undamped spring
    # (world/wall_contact.py).
    time_step_s=0.00004,
    contact_model="point",
    discrete_contact_approximation="lagged",
)


def planar3_tip_m(q_rad, lengths_m=PLANAR3_LINK_LENGTHS_M) -> np.ndarray:
    """The tip point (x, y) of a planar arm (this one's lengths by default) at joint angles
    `q_rad`, from the lengths alone: x = sum_i L_i cos(q_1 + ... + q_i), y = sum_i L_i sin(...)."""
    angles = np.cumsum(q_rad)
    return np.array([lengths_m @ np.cos(angles), lengths_m @ np.sin(angles)])


def planar_jacobian_from_lengths(q_rad, lengths_m=PLANAR3_LINK_LENGTHS_M) -> np.ndarray:
    """J (2 x n) of a planar arm's tip from the lengths alone (independent of Drake): with
    c_j = q_1 + ... + q_j, J_xi = -sum_{j >= i} L_j sin(c_j), J_yi = sum_{j >= i} L_j cos(c_j)."""
    c = np.cumsum(q_rad)
    L = np.asarray(lengths_m, dtype=float)
    return np.array([[-(L[i:] @ np.sin(c[i:])) for i in range(len(L))], [L[i:] @ np.cos(c[i:]) for i in range(len(L))]])
