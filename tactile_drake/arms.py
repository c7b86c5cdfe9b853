"""The arms: each parsed into a MultibodyPlant, with the index bookkeeping its systems need.

An elastic-joint arm has, per joint, a link-side and a motor-side degree of freedom on the same
axis, coupled only by the torque sensor's spring member (`systems/torque_sensor.py`).

Spring stiffness of the Tsetserukou arm (seed 000). The seed measures the arm's own stiffness at a
forearm contact 0.175 m from the elbow as k_r = 3468.6 N/m, from the elbow joint's angle and torque
(eq. 4 with P_C = 0.175 m; r cos(phi) = P_C, so k_i = dtau / (P_C^2 dtheta)). A point on the forearm
at distance P_C from the elbow, pushed normal to the forearm, sees the elbow's joint stiffness as
k = k_joint / P_C^2; the motor encoders read the motor side, which the high-gain position loop holds,
so the deflection they see across a stiff contact is the spring member's own, and
k_joint = k_s4 = 3468.6 * 0.175^2 = 106 Nm/rad. All four spring members use the same
photo-interrupter over the same travel, so they are sized for one full-scale deflection,
4.5 Nm / 106 Nm/rad = 0.0425 rad, and their stiffnesses scale with their ranges:
k_s = (294, 247, 106, 106) Nm/rad for ranges (12.5, 10.5, 4.5, 4.5) Nm. With the shoulder's springs
in series too, the Cartesian stiffness at mid-forearm is 1.5-7 kN/m over the elbow's range (1.5 kN/m at 30 degrees, 5.4 at 90)
(`forearm_contact_stiffness_n_per_m`), of the order of the seed's k_r.
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.paths import make_parser

ARM_NAMES = ("tsetserukou",)


@dataclasses.dataclass(frozen=True)
class ElasticJointParameters:
    """Per-joint constants of an elastic-joint arm; every array has one entry per joint."""

    joint_names: tuple  # link-side joints; the motor side of joint "jN" is "jN_motor"
    spring_stiffness_nm_per_rad: np.ndarray  # k_s of the torque sensor's spring member
    spring_damping_nm_s_per_rad: np.ndarray  # the member's small structural damping
    sensor_full_scale_nm: np.ndarray  # torque sensor range (+/-)
    coulomb_friction_nm: np.ndarray  # harmonic drive Coulomb friction, link side
    friction_velocity_rad_per_s: float  # regularisation of the Coulomb friction (tanh)
    motor_torque_limit_nm: np.ndarray  # link-side torque a motor can give
    motor_encoder_resolution_rad: float  # link-side resolution of the motor encoder
    link_encoder_resolution_rad: float | None  # None where the arm has no link-side encoder
    upper_arm_length_m: float
    forearm_length_m: float
    forearm_radius_m: float


TSETSERUKOU = ElasticJointParameters(
    joint_names=("j1", "j2", "j3", "j4"),
    spring_stiffness_nm_per_rad=np.array([294.0, 247.0, 106.0, 106.0]),
    spring_damping_nm_s_per_rad=np.array([0.10, 0.10, 0.05, 0.05]),
    sensor_full_scale_nm=np.array([12.5, 10.5, 4.5, 4.5]),
    coulomb_friction_nm=np.array([0.30, 0.30, 0.15, 0.15]),
    friction_velocity_rad_per_s=0.05,
    motor_torque_limit_nm=np.array([30.0, 30.0, 15.0, 15.0]),
    # 500-line quadrature encoder (2000 counts per turn) behind a 100:1 harmonic drive.
    motor_encoder_resolution_rad=2.0 * np.pi / (2000 * 100),
    link_encoder_resolution_rad=None,
    upper_arm_length_m=0.308,
    forearm_length_m=0.241,
    forearm_radius_m=0.030,
)


@dataclasses.dataclass(frozen=True)
class ElasticArm:
    """An elastic-joint arm in a plant: its parameters and where its joints live in q and v."""

    name: str
    model_instance: object  # pydrake ModelInstanceIndex
    params: ElasticJointParameters
    link_q: np.ndarray  # indices of the link-side angles in the plant's q
    motor_q: np.ndarray
    link_v: np.ndarray  # indices of the link-side rates in the plant's v
    motor_v: np.ndarray
    num_positions: int  # of the whole plant
    num_velocities: int

    @property
    def num_joints(self) -> int:
        return len(self.link_q)


def add_arm(plant: MultibodyPlant, name: str = "tsetserukou") -> object:
    """Parses the arm `name` into `plant` and welds its base to the world.

    Returns the model instance; call `elastic_arm(plant, instance)` after `Finalize()`.
    """
    if name not in ARM_NAMES:
        raise ValueError(f"unknown arm {name!r}; available: {', '.join(ARM_NAMES)}")
    (instance,) = make_parser(plant).AddModels(
        url="package://tactile_drake/tsetserukou/tsetserukou_arm.sdf"
    )
    plant.WeldFrames(
        plant.world_frame(), plant.GetFrameByName("shoulder_base", instance), RigidTransform()
    )
    return instance


def elastic_arm(plant: MultibodyPlant, instance, params=TSETSERUKOU) -> ElasticArm:
    """The index bookkeeping of a finalized plant's elastic arm."""
    link = [plant.GetJointByName(n, instance) for n in params.joint_names]
    motor = [plant.GetJointByName(n + "_motor", instance) for n in params.joint_names]
    return ElasticArm(
        name=plant.GetModelInstanceName(instance),
        model_instance=instance,
        params=params,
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


def forearm_contact_stiffness_n_per_m(link_angles_rad, distance_from_elbow_m, params=TSETSERUKOU):
    """Cartesian stiffness, for a force normal to the forearm in the arm's x-z plane (joints 1
    and 4 moving, 2 and 3 at zero), of the springs of joints 1 and 4 in series at a point on the
    forearm `distance_from_elbow_m` from the elbow. Motor sides are held by the position loop.

    The lever arm of a force normal to the forearm about the elbow is d; about the shoulder it is
    d + L1 cos(theta_4) (the elbow's projection on the forearm's direction).
    """
    d = distance_from_elbow_m
    lever_1 = d + params.upper_arm_length_m * np.cos(link_angles_rad[3])
    k = params.spring_stiffness_nm_per_rad
    compliance = lever_1**2 / k[0] + d**2 / k[3]
    return 1.0 / compliance
