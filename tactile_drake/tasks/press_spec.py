"""The press task's section of a scenario (`press:`): its fields with their units, and the
checks the types alone do not make."""

import dataclasses
import typing

from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_positive


@dataclasses.dataclass
class PressSpec:
    # Joint angles at t = 0 (one per joint of the arm), degrees.
    start_angles_deg: typing.List[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0, 0.0, 100.0]
    )
    # Joint velocities of the approach, degrees per second.
    approach_velocity_deg_per_s: typing.List[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0, 0.0, -8.0]
    )
    # Normal force to hold once in contact, newtons.
    force_setpoint_n: float = 3.0
    # Where that force is taken to act: distance from the elbow along the forearm, metres.
    contact_lever_m: float = 0.12
    # External elbow torque that ends the approach, newton-metres.
    contact_threshold_nm: float = 0.08


def check_press_spec(press: PressSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check of the press section; ScenarioError naming the key."""
    check_lengths(press, "press", ("start_angles_deg", "approach_velocity_deg_per_s"), num_joints)
    check_positive(press, "press", ("force_setpoint_n", "contact_lever_m", "contact_threshold_nm"))
    if not press.force_setpoint_n <= 10.0:
        raise ScenarioError("press.force_setpoint_n: at most 10 N keeps the forearm safe")
    if not any(press.approach_velocity_deg_per_s):
        raise ScenarioError("press.approach_velocity_deg_per_s: at least one joint must move")
