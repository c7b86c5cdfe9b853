"""The tactile_avoidance task's section of a scenario (`avoidance:`): its fields with their
units, and the checks the types alone do not make."""

import dataclasses
import math
import typing

from tactile_drake.arms import arm_description
from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_positive


@dataclasses.dataclass
class AvoidanceSpec:
    # Joint angles at t = 0 (one per joint of the arm), degrees.
    start_angles_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0, 30.0])
    # The target as joint angles (one per joint), degrees; empty when `target_tip_m` gives it.
    target_angles_deg: typing.List[float] = dataclasses.field(default_factory=list)
    # Or the target as a tip position [x, y, z] in the arm's plane (y = 0), metres.
    target_tip_m: typing.List[float] = dataclasses.field(default_factory=list)
    # The elbow's branch for a tip target: 1 bent forward (theta_4 > 0), -1 backward.
    elbow_sign: float = 1.0
    # Joint-space speed of the free motion until the first contact, degrees per second: the
    # impact's force grows with it (about 8 N on aluminium at 6 deg/s, 15 N at 12).
    approach_speed_deg_per_s: float = 6.0
    # Joint-space speed of the following and of the free motion after it, degrees per second.
    speed_deg_per_s: float = 12.0
    # The elbow's speed while it probes the object's stiffness, degrees per second.
    probe_speed_deg_per_s: float = 3.0
    # The contact force magnitude held while following the outline, newtons.
    force_setpoint_n: float = 2.0
    # Joint impedance stiffness against safe objects (one per joint), Nm/rad; 0.3 times against
    # dangerous ones.
    stiffness_nm_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [60.0, 60.0, 30.0, 30.0])
    # Desired inertia of the joint impedance (one per joint), kg m^2: no less than the links' own
    # (about 0.3 about the shoulder, 0.05 about the elbow), or the inertial torques that the
    # gravity observer reads as external drive the arm into chatter on a rigid object.
    inertia_kg_m2: typing.List[float] = dataclasses.field(default_factory=lambda: [0.4, 0.4, 0.1, 0.1])
    # k_r = scale * the arm model's k_r at the contact (1: the model as it is).
    arm_stiffness_scale: float = 1.0
    # The tip this near the target counts as reached, metres.
    target_tolerance_m: float = 0.01


def check_avoidance_spec(avoidance: AvoidanceSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check of the avoidance section; ScenarioError naming the key."""
    check_lengths(avoidance, "avoidance", ("start_angles_deg", "stiffness_nm_per_rad", "inertia_kg_m2"), num_joints)
    for key in ("stiffness_nm_per_rad", "inertia_kg_m2"):
        if min(getattr(avoidance, key)) <= 0:
            raise ScenarioError(f"avoidance.{key}: must be positive, got {getattr(avoidance, key)}")
    if bool(avoidance.target_angles_deg) == bool(avoidance.target_tip_m):
        raise ScenarioError("avoidance: give the target as target_angles_deg or as target_tip_m, not both")
    if avoidance.target_angles_deg:
        check_lengths(avoidance, "avoidance", ("target_angles_deg",), num_joints)
    if avoidance.target_tip_m and (len(avoidance.target_tip_m) != 3 or avoidance.target_tip_m[1] != 0):
        raise ScenarioError(f"avoidance.target_tip_m: expected [x, 0, z] in the arm's plane, got {avoidance.target_tip_m}")
    elastic = arm_description(scenario.arm).elastic
    if avoidance.target_tip_m and elastic is not None:
        reach = elastic.upper_arm_length_m + elastic.forearm_length_m
        distance = math.hypot(avoidance.target_tip_m[0], avoidance.target_tip_m[2])
        if distance >= reach:
            raise ScenarioError(f"avoidance.target_tip_m: {distance:.3f} m from the shoulder, out of the arm's reach ({reach:.3f} m)")
    if avoidance.elbow_sign not in (1.0, -1.0):
        raise ScenarioError(f"avoidance.elbow_sign: expected 1 or -1, got {avoidance.elbow_sign!r}")
    check_positive(avoidance, "avoidance", ("approach_speed_deg_per_s", "speed_deg_per_s", "probe_speed_deg_per_s", "target_tolerance_m"))
    if not 0 < avoidance.force_setpoint_n <= 5.0:
        raise ScenarioError(f"avoidance.force_setpoint_n: must be in (0, 5] N, got {avoidance.force_setpoint_n!r}")
    check_positive(avoidance, "avoidance", ("arm_stiffness_scale",))
