"""The arm registry: one module per arm, each an `ArmDescription` (see `description.py`).

Adding an arm means adding its model under `models/`, one module here, and its line in `ARMS`.
It may import `base` only: every layer above reads the arms.
"""

from tactile_drake.arms.description import ArmDescription
from tactile_drake.arms.panda import PANDA
from tactile_drake.arms.planar3 import PLANAR3
from tactile_drake.arms.planar4 import PLANAR4
from tactile_drake.arms.tsetserukou import TSETSERUKOU
from tactile_drake.arms.wam import WAM

ARMS = {description.name: description for description in (TSETSERUKOU, WAM, PLANAR3, PLANAR4, PANDA)}
# The arms this package describes, which a scenario's `arm_model:` may not replace.
BUILT_IN_ARMS = tuple(ARMS)


def arm_names() -> tuple:
    """Every registered arm's name: the built-in ones and those registered since."""
    return tuple(ARMS)


def register_arm(description: ArmDescription) -> None:
    """Adds `description` to the registry (a scenario's `arm_model:`, `arms/model_file.py`), or
    replaces an arm registered so under the same name; ValueError for a built-in arm's name."""
    if description.name in BUILT_IN_ARMS:
        raise ValueError(f"{description.name!r} is a built-in arm; name the arm another way")
    ARMS[description.name] = description


def unregister_arm(name: str) -> None:
    """Takes a registered (not built-in) arm out of the registry; nothing for an unknown name."""
    if name in BUILT_IN_ARMS:
        raise ValueError(f"{name!r} is a built-in arm")
    ARMS.pop(name, None)


def arm_description(name: str) -> ArmDescription:
    """The description of the arm `name`; ValueError naming the known arms otherwise."""
    try:
        return ARMS[name]
    except KeyError:
        raise ValueError(f"unknown arm {name!r}; available: {', '.join(arm_names())}") from None
