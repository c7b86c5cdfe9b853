"""The `tactile_avoidance` task's diagram (seed 000 section IV): reach for a target, meet an
unknown obstacle, measure it, soften, follow its outline at constant force, reach the target."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm_model import ArmModel
from tactile_drake.arms import ElasticArm
from tactile_drake.contour_following import planar_inverse_kinematics
from tactile_drake.scenario import AvoidanceSpec, Scenario
from tactile_drake.station import (
    Station,
    add_elastic_arm_plant,
    add_line_locator,
    add_observers,
    finish,
    set_resting_start,
)
from tactile_drake.systems.contact_estimator import ContactEstimator, StiffnessProbeParams
from tactile_drake.systems.contour_tracker import ContourTracker, ContourTrackerParams
from tactile_drake.systems.joint_impedance_controller import JointImpedanceController
from tactile_drake.systems.press_controller import TSETSERUKOU_PRESS_GAINS


def target_angles_rad(arm: ElasticArm, avoidance: AvoidanceSpec) -> np.ndarray:
    """The target as link angles: given, or from the tip position by the planar inverse
    kinematics (joints 2 and 3 at 0)."""
    if avoidance.target_angles_deg:
        return np.radians(avoidance.target_angles_deg)
    x, _, z = avoidance.target_tip_m
    theta1, theta4 = planar_inverse_kinematics(
        x, z, arm.params.upper_arm_length_m, arm.params.forearm_length_m, avoidance.elbow_sign
    )
    return np.array([theta1, 0.0, 0.0, theta4])


def avoidance_estimator_params(arm: ElasticArm, probe_stiffness_nm_per_rad: float, scale: float) -> StiffnessProbeParams:
    """The estimator's model of the arm's stiffness while it probes: the elbow's spring (its
    motor angle is the measurement) and, at the other joints, spring, motor position loop and the
    stiff probing impedance in series."""
    k_s = arm.params.spring_stiffness_nm_per_rad
    k_p = TSETSERUKOU_PRESS_GAINS.motor_stiffness_nm_per_rad
    joint_stiffness = 1.0 / (1.0 / k_s + 1.0 / k_p + 1.0 / probe_stiffness_nm_per_rad)
    joint_stiffness[3] = k_s[3]
    return StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=joint_stiffness, arm_stiffness_scale=scale)


def build_tactile_avoidance(scenario: Scenario, meshcat=None) -> Station:
    """The `tactile_avoidance` task: observers, contact estimator, contour tracker, joint
    impedance and the gatherer of contact points, on the elastic arm.

    Args:
        scenario: a validated scenario with task `tactile_avoidance`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    arm, encoders = parts.arm, parts.encoders
    avoidance = scenario.avoidance
    period = scenario.sensor.period_s
    link_start = np.radians(avoidance.start_angles_deg)
    set_resting_start(parts.plant, arm, link_start)
    gravity_observer, momentum_observer = add_observers(builder, scenario, parts)
    target = target_angles_rad(arm, avoidance)
    tracker_params = ContourTrackerParams(
        target_rad=target,
        moving_joints=(np.abs(target - link_start) > 1e-9).astype(float),
        speed_rad_per_s=np.radians(avoidance.speed_deg_per_s),
        approach_speed_rad_per_s=np.radians(avoidance.approach_speed_deg_per_s),
        force_setpoint_n=avoidance.force_setpoint_n,
        nominal_stiffness_nm_per_rad=np.asarray(avoidance.stiffness_nm_per_rad, dtype=float),
        probe_speed_rad_per_s=np.radians(avoidance.probe_speed_deg_per_s),
    )
    estimator = builder.AddNamedSystem(
        "contact_estimator",
        ContactEstimator(
            ArmModel(arm.name),
            avoidance_estimator_params(arm, tracker_params.probe_stiffness_nm_per_rad, avoidance.arm_stiffness_scale),
            period,
        ),
    )
    tracker = builder.AddNamedSystem("contour_tracker", ContourTracker(ArmModel(arm.name), link_start, tracker_params, period))
    impedance = builder.AddNamedSystem(
        "joint_impedance_controller",
        JointImpedanceController(arm, avoidance.inertia_kg_m2, ArmModel(arm.name).torque_nm(link_start), period_s=period),
    )

    external = gravity_observer.GetOutputPort("external_torque_nm")
    link_angles = gravity_observer.GetOutputPort("link_angles_rad")
    builder.Connect(encoders.GetOutputPort("motor_angles_rad"), estimator.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("contact"), estimator.GetInputPort("contact"))
    for system in (estimator, tracker):
        builder.Connect(external, system.GetInputPort("external_torque_nm"))
        builder.Connect(link_angles, system.GetInputPort("link_angles_rad"))
    # The arm moves at several degrees per second: the momentum observer's flag does not mistake
    # its accelerations for contact, where the gravity observer's does (issue 3's benchmark). Its
    # torque estimate lags by 1/K = 40 ms, which the force loop and the impedance cannot take.
    builder.Connect(momentum_observer.GetOutputPort("contact"), tracker.GetInputPort("contact"))
    builder.Connect(tracker.GetOutputPort("measure"), estimator.GetInputPort("measure"))
    for name in ("estimate", "contact_distance_m", "push_direction", "contact_force_n"):
        builder.Connect(estimator.GetOutputPort(name), tracker.GetInputPort(name))
    builder.Connect(tracker.GetOutputPort("desired_angles_rad"), impedance.GetInputPort("desired_angles_rad"))
    builder.Connect(tracker.GetOutputPort("stiffness_nm_per_rad"), impedance.GetInputPort("stiffness_nm_per_rad"))
    for name in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(name), impedance.GetInputPort(name))
    for name in ("motor_angles_rad", "motor_velocities_rad_per_s"):
        builder.Connect(encoders.GetOutputPort(name), impedance.GetInputPort(name))
    builder.Connect(impedance.GetOutputPort("motor_torque_command_nm"), parts.drive.GetInputPort("motor_torque_command_nm"))
    lines = add_line_locator(
        builder, "contact_point_gatherer", arm, period, link_angles, tracker.GetOutputPort("following"), estimator.GetOutputPort("push_direction")
    )
    builder.Connect(tracker.GetOutputPort("indentation_m"), lines.GetInputPort("indentation_m"))
    builder.Connect(tracker.GetOutputPort("contact_distance_m"), lines.GetInputPort("contact_distance_m"))
    builder.Connect(estimator.GetOutputPort("contact_force_n"), lines.GetInputPort("contact_force_n"))

    logs = {
        "estimate": estimator.GetOutputPort("estimate"),
        "contact_distance_m": estimator.GetOutputPort("contact_distance_m"),
        "contact_force_estimate_n": tracker.GetOutputPort("contact_force_n"),
        "stage": tracker.GetOutputPort("stage"),
        "desired_angles_rad": tracker.GetOutputPort("desired_angles_rad"),
        "stiffness_nm_per_rad": tracker.GetOutputPort("stiffness_nm_per_rad"),
        "compliant_angles_rad": impedance.GetOutputPort("compliant_angles_rad"),
    }
    observers = (gravity_observer, momentum_observer)
    final_ports = {"line_points": lines.GetOutputPort("points"), "touch_lines": lines.GetOutputPort("touch_lines")}
    return finish(builder, scenario, parts, observers, logs, meshcat, final_ports)
