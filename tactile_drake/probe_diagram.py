"""The `stiffness_probe` task's diagram (seed 000 Fig. 3): joints 1 and 4 move at constant
velocity into an object while the contact estimator locates the contact and measures k_o."""

import functools

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm_model import ArmModel
from tactile_drake.arms import ElasticArm
from tactile_drake.scenario import Scenario
from tactile_drake.station import (
    Station,
    add_elastic_arm_plant,
    add_line_locator,
    add_observers,
    finish,
    set_resting_start,
)
from tactile_drake.systems.contact_estimator import ContactEstimator, StiffnessProbeParams
from tactile_drake.systems.press_controller import TSETSERUKOU_PRESS_GAINS
from tactile_drake.systems.probe_controller import ProbeController, sinusoid_reference

# The forearm's turn between two lines of the slide. It rolls slowly over the post, and a change
# d_delta of the indentation between two lines moves their meeting by d_delta / turn along them:
# at 1 degree the points are within 0.5-0.8 mm on the stiff posts and 3.7 mm on rubber sponge,
# at the avoidance's 0.5 degree 4-5 mm.
SLIDE_TURN_RAD = np.radians(1.0)


def probe_estimator_params(arm: ElasticArm, scale: float) -> StiffnessProbeParams:
    """The estimator's model of the arm's stiffness: the elbow's spring (its motor angle is the
    measurement) and, at the other joints, spring and motor position loop in series."""
    k_s = arm.params.spring_stiffness_nm_per_rad
    k_p = TSETSERUKOU_PRESS_GAINS.motor_stiffness_nm_per_rad
    joint_stiffness = 1.0 / (1.0 / k_s + 1.0 / k_p)
    joint_stiffness[3] = k_s[3]
    return StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=joint_stiffness, arm_stiffness_scale=scale)


def build_stiffness_probe(scenario: Scenario, meshcat=None, arm_stiffness_scale: float | None = None) -> Station:
    """The `stiffness_probe` task (seed 000 Fig. 3): the arm moves at constant joint velocity into
    an object; the contact estimator locates the contact and measures the object's stiffness.

    Args:
        arm_stiffness_scale: the k_r calibration; None takes the scenario's.
    """
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    arm, encoders = parts.arm, parts.encoders
    probe = scenario.probe
    link_start = np.radians(probe.start_angles_deg)
    motor_start = set_resting_start(parts.plant, arm, link_start)
    gravity_observer, momentum_observer = add_observers(builder, scenario, parts)
    period = scenario.sensor.period_s
    scale = probe.arm_stiffness_scale if arm_stiffness_scale is None else arm_stiffness_scale
    estimator = builder.AddNamedSystem(
        "contact_estimator", ContactEstimator(ArmModel(arm.name), probe_estimator_params(arm, scale or 1.0), period)
    )
    reference = None
    if probe.motion == "sinusoid":
        reference = functools.partial(
            sinusoid_reference, start_rad=motor_start, amplitude_rad=np.radians(probe.amplitude_deg), period_s=probe.period_s
        )
    controller = builder.AddNamedSystem(
        "probe_controller",
        ProbeController(
            arm,
            start_angles_rad=motor_start,
            velocity_rad_per_s=np.radians(probe.velocity_deg_per_s),
            reference=reference,
            slide_velocity_rad_per_s=np.radians(probe.slide_velocity_deg_per_s) if any(probe.slide_velocity_deg_per_s) else None,
            slide_force_n=probe.slide_force_n,
            hold_torque_nm=ArmModel(arm.name).torque_nm(link_start),
            safety_torque_nm=np.full(arm.num_joints, probe.safety_torque_nm),
            period_s=period,
        ),
    )
    angles = encoders.GetOutputPort("motor_angles_rad")
    builder.Connect(angles, estimator.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("external_torque_nm"), estimator.GetInputPort("external_torque_nm"))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), estimator.GetInputPort("link_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("contact"), estimator.GetInputPort("contact"))
    builder.Connect(angles, controller.GetInputPort("motor_angles_rad"))
    builder.Connect(encoders.GetOutputPort("motor_velocities_rad_per_s"), controller.GetInputPort("motor_velocities_rad_per_s"))
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(estimator.GetOutputPort("estimate"), controller.GetInputPort("estimate"))
    builder.Connect(estimator.GetOutputPort("contact_distance_m"), controller.GetInputPort("contact_distance_m"))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), controller.GetInputPort("link_angles_rad"))
    builder.Connect(estimator.GetOutputPort("push_direction"), controller.GetInputPort("push_direction"))
    lines = add_line_locator(
        builder,
        "line_contact_locator",
        arm,
        period,
        gravity_observer.GetOutputPort("link_angles_rad"),
        controller.GetOutputPort("sliding"),
        estimator.GetOutputPort("push_direction"),
        SLIDE_TURN_RAD,
        SLIDE_TURN_RAD,  # paired with the line just before: the slide turns a few degrees only
    )
    builder.Connect(controller.GetOutputPort("motor_torque_command_nm"), parts.drive.GetInputPort("motor_torque_command_nm"))
    logs = {
        "estimate": estimator.GetOutputPort("estimate"),
        "contact_distance_m": estimator.GetOutputPort("contact_distance_m"),
        "motor_torque_command_nm": controller.GetOutputPort("motor_torque_command_nm"),
        "probe_phase": controller.GetOutputPort("phase"),
    }
    observers = (gravity_observer, momentum_observer)
    return finish(builder, scenario, parts, observers, logs, meshcat, {"line_points": lines.GetOutputPort("points")})

