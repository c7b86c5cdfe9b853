"""An elastic-joint arm parsed into a MultibodyPlant, with the index bookkeeping its systems need.

An elastic-joint arm has, per joint, a link-side and a motor-side degree of freedom on the same
axis, coupled only by the torque sensor's spring member (`hardware/torque_sensor.py`).
"""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms.description import ElasticJointParameters
from tactile_drake.arms.plant_arm import PlantArm, joint_indices, plant_arm_fields


@dataclasses.dataclass(frozen=True)
class ElasticArm(PlantArm):
    """An elastic-joint arm in a plant: its description and where its joints live in q and v."""

    link_q: np.ndarray  # indices of the link-side angles in the plant's q
    motor_q: np.ndarray
    link_v: np.ndarray  # indices of the link-side rates in the plant's v
    motor_v: np.ndarray

    @property
    def params(self) -> ElasticJointParameters:
        return self.description.elastic


def elastic_arm(plant: MultibodyPlant, instance) -> ElasticArm:
    """The index bookkeeping of a finalized plant's elastic arm (the model instance's name is the
    arm's)."""
    fields = plant_arm_fields(plant, instance)
    description = fields["description"]
    if description.elastic is None:
        raise ValueError(f"arm {description.name} has rigid joints: it has no motor side")
    link_q, link_v = joint_indices(plant, instance, description.joint_names)
    motor_q, motor_v = joint_indices(plant, instance, [n + "_motor" for n in description.joint_names])
    return ElasticArm(**fields, link_q=link_q, motor_q=motor_q, link_v=link_v, motor_v=motor_v)


def set_arm_angles(plant, plant_context, arm: ElasticArm, link_angles_rad, motor_angles_rad=None):
    """Sets link (and motor, default equal) angles of the arm in `plant_context`."""
    q = plant.GetPositions(plant_context)
    q[arm.link_q] = link_angles_rad
    q[arm.motor_q] = link_angles_rad if motor_angles_rad is None else motor_angles_rad
    plant.SetPositions(plant_context, q)
