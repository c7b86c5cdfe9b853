"""A rigid-joint arm parsed into a MultibodyPlant (seeds 001 and 002), with the index bookkeeping
its systems need: one degree of freedom per joint, driven by the plant's actuation input."""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms.plant_arm import PlantArm, joint_indices, plant_arm_fields


@dataclasses.dataclass(frozen=True)
class RigidArm(PlantArm):
    """A rigid-joint arm in a plant: its description and where its joints live in q and v."""

    q: np.ndarray  # indices of the joint angles in the plant's q, base to tip
    v: np.ndarray  # indices of the joint rates in the plant's v


def rigid_arm(plant: MultibodyPlant, instance) -> RigidArm:
    """The index bookkeeping of a finalized plant's rigid arm (the model instance's name is the
    arm's)."""
    fields = plant_arm_fields(plant, instance)
    description = fields["description"]
    if description.elastic is not None:
        raise ValueError(f"arm {description.name} has elastic joints: use elastic_arm")
    q, v = joint_indices(plant, instance, description.joint_names)
    return RigidArm(**fields, q=q, v=v)
