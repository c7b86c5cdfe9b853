"""The WAM's plant and what every WAM diagram shares: the arm (with its stiction), the scene's
objects, the encoders and the ground truth of its contacts."""

import dataclasses

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import add_arm
from tactile_drake.arms.rigid import RigidArm, rigid_arm
from tactile_drake.arms.wam import ACTIVE_JOINTS, COULOMB_FRICTION_NM
from tactile_drake.core.station import scale_resolution_hints
from tactile_drake.hardware.incremental_encoders import IncrementalEncoders
from tactile_drake.hardware.joint_stiction import JointStiction
from tactile_drake.world.objects import add_object
from tactile_drake.world.truth import ContactTruth

# 4096-count encoders behind the WAM's cable reductions (about 42:1 at the shoulder): a count is
# 2 pi / (4096 * 42) = 3.7e-5 rad at the joint.
ENCODER_RESOLUTION_RAD = 2.0 * np.pi / (4096 * 42)

# The stiff PD that locks the shoulder roll at zero (the seed: "high gain PD"), as a PD-controlled
# actuator of the plant, which SAP applies implicitly: stable at any gain at the plant's step,
# where an explicit PD at 1 kHz rings (the roll's ringing couples into the yaw and pitch torques
# and spoils identification). N m/rad and N m s/rad; the roll turns by 1e-4 rad under the
# couplings of the seed's motions.
ROLL_HOLD_GAINS = PdControllerGains(p=2.0e4, d=200.0)

# The stiction's bristles, per controlled joint (hardware/joint_stiction.py says why).
BRISTLE_STIFFNESS_NM_PER_RAD = np.array([5000.0, 5000.0, 1000.0])
BRISTLE_DAMPING_NM_S_PER_RAD = np.array([10.0, 10.0, 5.0])


@dataclasses.dataclass(frozen=True)
class WamParts:
    plant: object  # MultibodyPlant
    scene_graph: object
    arm: RigidArm
    objects: list  # of PlacedObject
    encoders: IncrementalEncoders
    stiction: JointStiction | None
    truth: ContactTruth  # for the logs and scores only


def wam_plant_config(time_step_s: float) -> MultibodyPlantConfig:
    """The WAM's default plant (its `ArmDescription`: SAP, hydroelastic contact) stepping every
    `time_step_s`: for runs that have no scenario, such as the identification's experiments."""
    config = arm_description("wam").default_plant_config()
    config.time_step = time_step_s
    return config


def add_wam_and_objects(builder, plant_config: MultibodyPlantConfig, object_specs=(), resolution_scale: float = 1.0):
    """The plant alone (`plant_config`): the WAM, its roll held by its PD actuator at zero, and
    the objects, finalized. Returns (plant, scene_graph, RigidArm, objects)."""
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    instance = add_arm(plant, "wam")
    roll = plant.GetJointActuatorByName(plant.GetJointByName("shoulder_roll", instance).name(), instance)
    roll.set_controller_gains(ROLL_HOLD_GAINS)
    scale_resolution_hints(plant, scene_graph, instance, resolution_scale)
    objects = [add_object(plant, spec, resolution_scale) for spec in object_specs]
    plant.Finalize()
    # The desired state of the PD-controlled roll: zero (the other joints' entries are unused).
    hold = builder.AddNamedSystem("roll_hold_setpoint", ConstantVectorSource(np.zeros(2 * plant.num_actuated_dofs(instance))))
    builder.Connect(hold.get_output_port(), plant.get_desired_state_input_port(instance))
    return plant, scene_graph, rigid_arm(plant, instance), objects


def add_wam_plant(builder, plant_config: MultibodyPlantConfig, object_specs=(), resolution_scale: float = 1.0, stiction: bool = True,
                  encoder_resolution_rad: float = ENCODER_RESOLUTION_RAD, sensor_period_s: float = 0.001) -> WamParts:
    """The plant (`plant_config`) with the WAM, the objects, the joints' Coulomb
    friction with stiction (or none), the encoders and the contact truth; the actuation input is
    left for the controller."""
    plant, scene_graph, arm, objects = add_wam_and_objects(builder, plant_config, object_specs, resolution_scale)
    state = plant.get_state_output_port()
    friction = None
    if stiction:
        friction = builder.AddNamedSystem("joint_stiction", JointStiction(arm.num_positions, arm.v[ACTIVE_JOINTS], COULOMB_FRICTION_NM, plant_config.time_step, BRISTLE_STIFFNESS_NM_PER_RAD, BRISTLE_DAMPING_NM_S_PER_RAD, arm.num_velocities))
        builder.Connect(state, friction.GetInputPort("plant_state"))
        builder.Connect(friction.GetOutputPort("generalized_force_nm"), plant.get_applied_generalized_force_input_port())
    encoders = builder.AddNamedSystem("encoders", IncrementalEncoders(arm.num_positions, arm.num_velocities, arm.q, encoder_resolution_rad, sensor_period_s))
    builder.Connect(state, encoders.GetInputPort("plant_state"))
    truth = builder.AddNamedSystem("contact_truth", ContactTruth(plant, arm.model_instance))
    builder.Connect(plant.get_contact_results_output_port(), truth.GetInputPort("contact_results"))
    return WamParts(plant, scene_graph, arm, objects, encoders, friction, truth)


def set_wam_start(parts: WamParts, active_angles_rad) -> None:
    """The default state: the three controlled joints at these angles, the roll at zero, at rest."""
    for index, angle in zip(ACTIVE_JOINTS, active_angles_rad):
        name = parts.arm.description.joint_names[index]
        parts.plant.GetJointByName(name, parts.arm.model_instance).set_default_angle(float(angle))


def connect_actuation(builder, parts: WamParts, port) -> None:
    """The controller's four joint torques to the plant (the roll's entry adds to its PD hold)."""
    builder.Connect(port, parts.plant.get_actuation_input_port(parts.arm.model_instance))
