"""The stiffness_probe task's section of a scenario (`probe:`): its fields with their units,
and the checks the types alone do not make."""

import dataclasses
import typing

from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_positive


@dataclasses.dataclass
class ProbeSpec:
    # Joint angles at t = 0 (one per joint of the arm), degrees.
    start_angles_deg: typing.List[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0, 0.0, 100.0]
    )
    # Constant joint velocities of the probe (seed 000 Fig. 3: joints 1 and 4), degrees per second.
    velocity_deg_per_s: typing.List[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0, 0.0, -8.0]
    )
    # External torque at any joint that stops the probe, newton-metres.
    safety_torque_nm: float = 2.5
    # k_r = scale * the arm model's k_r at the contact (1: the model as it is).
    arm_stiffness_scale: float = 1.0
    # constant_velocity (the probe) or sinusoid: start + amplitude sin(2 pi t / period).
    motion: str = "constant_velocity"
    # Amplitudes of the sinusoid (one per joint), degrees.
    amplitude_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    # Period of the sinusoid, seconds.
    period_s: float = 8.0
    # After the estimate, move on at these joint velocities along the object (seed 000 III-C),
    # less their part that would press it in or lift off it, degrees per second; all zero holds
    # still.
    slide_velocity_deg_per_s: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    # The normal force held while sliding, newtons.
    slide_force_n: float = 2.0


def check_probe_spec(probe: ProbeSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check of the probe section; ScenarioError naming the key."""
    check_lengths(probe, "probe", ("start_angles_deg", "velocity_deg_per_s", "amplitude_deg", "slide_velocity_deg_per_s"), num_joints)
    if probe.motion not in ("constant_velocity", "sinusoid"):
        raise ScenarioError(f"probe.motion: unknown motion {probe.motion!r}; expected constant_velocity or sinusoid")
    if probe.motion == "constant_velocity" and not any(probe.velocity_deg_per_s):
        raise ScenarioError("probe.velocity_deg_per_s: at least one joint must move")
    if not 0 < probe.slide_force_n <= 10.0:
        raise ScenarioError(f"probe.slide_force_n: must be in (0, 10] N, got {probe.slide_force_n!r}")
    check_positive(probe, "probe", ("period_s", "safety_torque_nm"))
    if not probe.arm_stiffness_scale > 0:
        raise ScenarioError("probe.arm_stiffness_scale: must be positive (1: the arm model's k_r)")
