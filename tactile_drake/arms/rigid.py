"""A rigid-joint arm parsed into a MultibodyPlant (seeds 001 and 002), with the index bookkeeping
its systems need: one degree of freedom per joint, driven by the plant's actuation input."""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import arm_description
from tactile_drake.arms.description import ArmDescription


@dataclasses.dataclass(frozen=True)
class RigidArm:
    """A rigid-joint arm in a plant: its description and where its joints live in q and v."""

    description: ArmDescription
    model_instance: object  # pydrake ModelInstanceIndex
    q: np.ndarray  # indices of the joint angles in the plant's q, base to tip
    v: np.ndarray  # indices of the joint rates in the plant's v
    num_positions: int  # of the whole plant
    num_velocities: int

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def num_joints(self) -> int:
        return len(self.q)


def rigid_arm(plant: MultibodyPlant, instance) -> RigidArm:
    """The index bookkeeping of a finalized plant's rigid arm (the model instance's name is the
    arm's)."""
    description = arm_description(plant.GetModelInstanceName(instance))
    if description.elastic is not None:
        raise ValueError(f"arm {description.name} has elastic joints: use elastic_arm")
    joints = [plant.GetJointByName(n, instance) for n in description.joint_names]
    return RigidArm(
        description=description,
        model_instance=instance,
        q=np.array([j.position_start() for j in joints]),
        v=np.array([j.velocity_start() for j in joints]),
        num_positions=plant.num_positions(),
        num_velocities=plant.num_velocities(),
    )
