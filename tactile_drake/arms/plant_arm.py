"""What an arm parsed into a MultibodyPlant is, whatever its joints (`elastic.py`, `rigid.py`):
its description, its model instance and the plant's sizes, and where a list of its joints lives
in the plant's q and v."""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import arm_description
from tactile_drake.arms.description import ArmDescription


@dataclasses.dataclass(frozen=True)
class PlantArm:
    """An arm in a plant: its description, its model instance and the whole plant's sizes; the
    subclass says where its joints live in q and v."""

    description: ArmDescription
    model_instance: object  # pydrake ModelInstanceIndex
    num_positions: int  # of the whole plant
    num_velocities: int

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def num_joints(self) -> int:
        return self.description.num_joints


def plant_arm_fields(plant: MultibodyPlant, instance) -> dict:
    """`PlantArm`'s fields for a finalized plant's arm (the model instance's name is the arm's)."""
    return {
        "description": arm_description(plant.GetModelInstanceName(instance)),
        "model_instance": instance,
        "num_positions": plant.num_positions(),
        "num_velocities": plant.num_velocities(),
    }


def joint_indices(plant: MultibodyPlant, instance, joint_names) -> tuple:
    """(indices in q, indices in v) of the named joints of the model instance, in their order."""
    joints = [plant.GetJointByName(name, instance) for name in joint_names]
    return np.array([j.position_start() for j in joints]), np.array([j.velocity_start() for j in joints])
