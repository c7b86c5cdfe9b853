"""The Franka Emika Panda: a 7-joint arm nobody here wrote, from the URDF of the `example-robot-data`
package (installed with pip: `pip install "tactile-drake[panda]"`), read from the package's
installed share folder and never copied into this repository.

The file is `panda_collision.urdf`, the package's Panda whose collision geometry is spheres and
cylinders (39 primitives over the links): Drake 1.58 parses it as it is, and its primitives are
the arm's contact geometry. (The package's `panda.urdf` has STL collision meshes, which Drake 1.58
refuses: "MakeConvexHull only applies to .obj, .vtk, and .gltf meshes".) The file declares no
actuators (it has no transmissions): the arm gets one per joint, with Franka's rated joint torques.
The fingers' prismatic joints are welded shut, their mimic coupling dropped.

The joints are rigid, with a joint-torque sensor on each, on the link side, as Franka's arm has
them (the task gives the sensors' parameters).
"""

import importlib.metadata
from pathlib import Path

from tactile_drake.arms.description import JOINT_TORQUE, ArmDescription

PANDA_PACKAGE = "example-robot-data"
# The rated joint torques (Franka's datasheet), N m.
PANDA_TORQUE_LIMITS_NM = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
PANDA_JOINTS = tuple(f"panda_joint{k}" for k in range(1, 8))
PANDA_LINKS = tuple(f"panda_link{k}" for k in range(1, 8))


def example_robot_data_share() -> Path:
    """The installed `example-robot-data` share folder (the root of its `package://` URLs);
    ModuleNotFoundError saying what to install where it is not installed."""
    try:
        distribution = importlib.metadata.distribution(PANDA_PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        raise ModuleNotFoundError(f'the panda arm needs the {PANDA_PACKAGE} package: pip install "tactile-drake[panda]"') from None
    share = Path(distribution.locate_file("cmeel.prefix/share/example-robot-data"))
    if not (share / "robots" / "panda_description").is_dir():
        raise FileNotFoundError(f"{PANDA_PACKAGE} is installed, but its Panda model is not under {share}")
    return share


PANDA = ArmDescription(
    name="panda",
    model_url="package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf",
    base_frame="panda_link0",
    joint_names=PANDA_JOINTS,
    joint_labels=tuple(f"joint {k}" for k in range(1, 8)),
    elastic=None,
    contact_links=PANDA_LINKS + ("panda_hand",),
    sensors=(JOINT_TORQUE,),
    package_map=lambda: {PANDA_PACKAGE: example_robot_data_share()},
    welded_joints=("panda_finger_joint1", "panda_finger_joint2"),
    joint_torque_limits_nm=PANDA_TORQUE_LIMITS_NM,
    # The primitives of non-adjacent links overlap in folded poses (the package's SRDF disables
    # 35 such pairs for its planners): the arm does not touch itself here.
    self_collisions=False,
)
