"""The `press` task's diagram: the forearm moves into an object and holds a set force."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm_model import ArmModel
from tactile_drake.scenario import Scenario
from tactile_drake.station import Station, add_elastic_arm_plant, add_observers, finish, set_resting_start
from tactile_drake.systems.press_controller import PressController


def build_press(scenario: Scenario, meshcat=None) -> Station:
    """The `press` task: the forearm moves into an object and holds a set force.

    Args:
        scenario: a validated scenario with task `press`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    arm, encoders = parts.arm, parts.encoders
    press = scenario.press
    link_start = np.radians(press.start_angles_deg)
    motor_start = set_resting_start(parts.plant, arm, link_start)
    gravity_observer, momentum_observer = add_observers(builder, scenario, parts)
    controller = builder.AddNamedSystem(
        "press_controller",
        PressController(
            arm,
            start_angles_rad=motor_start,
            approach_velocity_rad_per_s=np.radians(press.approach_velocity_deg_per_s),
            press_joint=3,
            force_setpoint_n=press.force_setpoint_n,
            contact_lever_m=press.contact_lever_m,
            contact_threshold_nm=press.contact_threshold_nm,
            hold_torque_nm=ArmModel(arm.name).torque_nm(link_start),
            period_s=scenario.sensor.period_s,
        ),
    )
    builder.Connect(encoders.GetOutputPort("motor_angles_rad"), controller.GetInputPort("motor_angles_rad"))
    builder.Connect(
        encoders.GetOutputPort("motor_velocities_rad_per_s"),
        controller.GetInputPort("motor_velocities_rad_per_s"),
    )
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(
        controller.GetOutputPort("motor_torque_command_nm"), parts.drive.GetInputPort("motor_torque_command_nm")
    )
    logs = {name: controller.GetOutputPort(name) for name in ("motor_torque_command_nm", "stage")}
    return finish(builder, scenario, parts, (gravity_observer, momentum_observer), logs, meshcat)
