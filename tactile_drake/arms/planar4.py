"""A planar 4-link direct-drive arm: seed 002's 3-link arm (`planar3`) with one more link, so that
the 2-D tip task leaves two degrees of redundancy (r = 2). The same joints about +z in the
horizontal plane, the same wrist force/torque sensor and tip sphere, and the same body names.

`models/planar4/planar4_arm.sdf` states the lengths and masses chosen and why. The constants
below are those of the model file, for the task and the tests: the model file is the one source
of the dynamics, and `tests/test_redundancy_two.py` checks the plant's kinematics against these
lengths.
"""

import numpy as np

from tactile_drake.arms.description import WRIST_FORCE_TORQUE, ArmDescription
from tactile_drake.arms.planar3 import PLANAR3, TIP_BODY

# Joint to joint, and joint 4 to the tip point (the centre of the tip sphere), metres.
PLANAR4_LINK_LENGTHS_M = np.array([0.30, 0.30, 0.25, 0.15])

PLANAR4 = ArmDescription(
    name="planar4",
    model_url="package://tactile_drake/planar4/planar4_arm.sdf",
    base_frame="base",
    joint_names=("j1", "j2", "j3", "j4"),
    joint_labels=("joint 1", "joint 2", "joint 3", "joint 4"),
    elastic=None,
    contact_links=(TIP_BODY,),
    sensors=(WRIST_FORCE_TORQUE,),
    # The 3-link arm's plant: a hundred steps per 4 ms control period, the seed's point-contact wall.
    time_step_s=PLANAR3.time_step_s,
    contact_model=PLANAR3.contact_model,
    discrete_contact_approximation=PLANAR3.discrete_contact_approximation,
)
