"""What the library knows of an arm before it is built: its model, joints, sensors and gains.

An `ArmDescription` is plain data. `core/station.py` builds the arm's plant from it, the scenario's
`arm:` key chooses it (`tactile_drake.arms.arm_description`), and scenario validation checks
per-joint lists against `num_joints`.
"""

import dataclasses
import typing

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig

# The sensors an arm can carry.
JOINT_TORQUE = "joint_torque"  # one torque sensor per joint (seed 000)
WRIST_FORCE_TORQUE = "wrist_force_torque"  # a six-axis sensor at the wrist (seed 002)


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


@dataclasses.dataclass(frozen=True)
class MotorLoopGains:
    """An arm's default motor-side position loop and the press controller's force loop."""

    motor_stiffness_nm_per_rad: np.ndarray  # motor-side position loop, per joint
    motor_damping_nm_s_per_rad: np.ndarray
    force_gain_rad_per_nm_s: float = 0.3  # reference rate per newton-metre of torque error
    max_press_rate_rad_per_s: float = 0.2
    # The safe stop, once the fault monitor has seen a sensor fail (or a contact passed the safety
    # limit): the motors held by this share of the loop's stiffness, its damping kept, so that
    # the arm gives way (and, in the joint impedance, this share of its stiffness).
    safe_stop_stiffness_ratio: float = 0.1


@dataclasses.dataclass(frozen=True)
class ArmDescription:
    """One arm: where its model is, which joints it has and whether they are elastic, which links
    may touch the world, what it senses, and its default gains."""

    name: str  # the scenario's `arm:` value
    model_url: str  # package://tactile_drake/... (or a package of `package_map`) of its SDFormat or URDF
    base_frame: str  # the frame welded to the world at the origin
    joint_names: tuple  # link-side joints, base to tip
    joint_labels: tuple  # for plots, one per joint
    elastic: ElasticJointParameters | None  # the spring members; None for rigid joints
    contact_links: tuple  # bodies whose contacts perception looks for
    sensors: tuple  # of JOINT_TORQUE, WRIST_FORCE_TORQUE
    # The elastic arm's motor loop and press joint (the index of the joint that presses a contact
    # on the last link in, the elbow); None for a rigid arm, whose task holds its own gains.
    default_gains: MotorLoopGains | None = None
    pressing_joint: int | None = None
    # The plant a scenario of this arm gets where its `plant_config` does not say otherwise: the
    # discrete step (s), the contact model and the discrete solver's approximation.
    time_step_s: float = 0.001
    contact_model: str = "hydroelastic_with_fallback"
    discrete_contact_approximation: str = "sap"
    # An arm whose model file lives outside this package (a model nobody here wrote, installed
    # with pip): () -> {package name: folder} for the `package://` URLs its file names, called
    # when the arm is parsed (so that a missing optional install fails there, saying what to
    # install); None for the package's own models.
    package_map: typing.Callable[[], dict] | None = None
    # Joints of the model file replaced by welds at their zero position (a gripper's fingers),
    # with the constraints that couple them (a URDF's mimic).
    welded_joints: tuple = ()
    # The rated joint torques (N m, one per joint): the torque sensors' full scale for a rigid arm
    # with joint-torque sensors, and an actuator with this limit on each joint the file leaves
    # unactuated; None where the file declares them all.
    joint_torque_limits_nm: tuple | None = None
    # Whether the arm's own collision geometries may touch each other (beyond the adjacent bodies,
    # which Drake filters); False excludes every pair within the arm (`parse.exclude_self_collisions`).
    self_collisions: bool = True

    def default_plant_config(self) -> MultibodyPlantConfig:
        """A fresh MultibodyPlantConfig with this arm's plant defaults."""
        return MultibodyPlantConfig(
            time_step=self.time_step_s,
            contact_model=self.contact_model,
            discrete_contact_approximation=self.discrete_contact_approximation,
        )

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    def __post_init__(self):
        if len(self.joint_labels) != self.num_joints:
            raise ValueError(f"arm {self.name}: {len(self.joint_labels)} joint labels for {self.num_joints} joints")
        if self.elastic is not None and tuple(self.elastic.joint_names) != tuple(self.joint_names):
            raise ValueError(f"arm {self.name}: the elastic parameters name other joints")
        if self.joint_torque_limits_nm is not None and len(self.joint_torque_limits_nm) != self.num_joints:
            raise ValueError(f"arm {self.name}: {len(self.joint_torque_limits_nm)} torque limits for {self.num_joints} joints")
        if self.pressing_joint is not None and not 0 <= self.pressing_joint < self.num_joints:
            raise ValueError(f"arm {self.name}: pressing_joint {self.pressing_joint} is not a joint")
        unknown = set(self.sensors) - {JOINT_TORQUE, WRIST_FORCE_TORQUE}
        if unknown:
            raise ValueError(f"arm {self.name}: unknown sensors {sorted(unknown)}")
