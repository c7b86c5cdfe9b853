"""An elastic-joint arm parsed into a MultibodyPlant, with the index bookkeeping its systems need.

An elastic-joint arm has, per joint, a link-side and a motor-side degree of freedom on the same
axis, coupled only by the torque sensor's spring member (`hardware/torque_sensor.py`).
"""

import dataclasses

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import arm_description
from tactile_drake.arms.description import ArmDescription, ElasticJointParameters


@dataclasses.dataclass(frozen=True)
class ElasticArm:
    """An elastic-joint arm in a plant: its description and where its joints live in q and v."""

    description: ArmDescription
    model_instance: object  # pydrake ModelInstanceIndex
    link_q: np.ndarray  # indices of the link-side angles in the plant's q
    motor_q: np.ndarray
    link_v: np.ndarray  # indices of the link-side rates in the plant's v
    motor_v: np.ndarray
    num_positions: int  # of the whole plant
    num_velocities: int

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def params(self) -> ElasticJointParameters:
        return self.description.elastic

    @property
    def num_joints(self) -> int:
        return len(self.link_q)


def elastic_arm(plant: MultibodyPlant, instance) -> ElasticArm:
    """The index bookkeeping of a finalized plant's elastic arm (the model instance's name is the
    arm's)."""
    description = arm_description(plant.GetModelInstanceName(instance))
    if description.elastic is None:
        raise ValueError(f"arm {description.name} has rigid joints: it has no motor side")
    link = [plant.GetJointByName(n, instance) for n in description.joint_names]
    motor = [plant.GetJointByName(n + "_motor", instance) for n in description.joint_names]
    return ElasticArm(
        description=description,
        model_instance=instance,
        link_q=np.array([j.position_start() for j in link]),
        motor_q=np.array([j.position_start() for j in motor]),
        link_v=np.array([j.velocity_start() for j in link]),
        motor_v=np.array([j.velocity_start() for j in motor]),
        num_positions=plant.num_positions(),
        num_velocities=plant.num_velocities(),
    )


def set_arm_angles(plant, plant_context, arm: ElasticArm, link_angles_rad, motor_angles_rad=None):
    """Sets link (and motor, default equal) angles of the arm in `plant_context`."""
    q = plant.GetPositions(plant_context)
    q[arm.link_q] = link_angles_rad
    q[arm.motor_q] = link_angles_rad if motor_angles_rad is None else motor_angles_rad
    plant.SetPositions(plant_context, q)
