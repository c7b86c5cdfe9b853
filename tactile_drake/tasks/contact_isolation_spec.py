"""The contact_isolation task's section of a scenario (`isolation:`): its fields with their units,
and the checks the types alone do not make."""

import dataclasses
import typing

from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_positive


@dataclasses.dataclass
class PushSpec:
    # The link pushed (a body of the arm: panda_link1 ... panda_link7, panda_hand).
    link: str = "panda_link4"
    # Where the push's line meets the link, [x, y, z] metres in the link's frame (on or near its
    # collision surface).
    point_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.08, 0.0, 0.0])
    # The push's direction, [x, y, z] in the world (its length does not matter).
    direction: typing.List[float] = dataclasses.field(default_factory=lambda: [1.0, 0.0, 0.0])
    # When the pusher starts in, seconds, and how long the push lasts, ramps in and out included.
    start_s: float = 1.0
    duration_s: float = 1.5
    # How far past the point its target lies, metres: the force is about 500 N/m times this
    # past the surface.
    press_m: float = 0.02
    # Where it parks, metres before the point, and how long it takes to drive in or out, seconds.
    approach_m: float = 0.04
    ramp_s: float = 0.3
    # The pushing sphere's radius, metres, and its material (sponge | rubber_sponge | rubber | wood | aluminium).
    radius_m: float = 0.02
    material: str = "rubber"
    # Its position loop's spring, N/m: the force it reaches is about this times press_m, and held
    # against the arm it is an object this stiff in series with its sphere.
    stiffness_n_per_m: float = 500.0


@dataclasses.dataclass
class ContactIsolationSpec:
    # The pose the arm holds, degrees, one per joint.
    hold_pose_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, -23.0, 0.0, -115.0, 0.0, 97.0, 46.0])
    # The hold's joint stiffness, N m/rad, and damping, N m s/rad, per joint.
    stiffness_nm_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
    damping_nm_s_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0])
    # The model error of the observer and of the hold's gravity: the fraction by which each
    # link's mass and its centre of mass (from its body's origin) are off, per joint, base to tip;
    # empty: the model file's. The observer's threshold allows for the same fractions.
    model_mass_error: typing.List[float] = dataclasses.field(default_factory=list)
    model_com_error: typing.List[float] = dataclasses.field(default_factory=list)
    # The momentum observer's gain K, 1/s.
    observer_gain_per_s: float = 25.0
    # The encoders: angle resolution (2^19 counts a turn), rad; rate resolution, rad/s.
    angle_resolution_rad: float = 1.2e-5
    velocity_resolution_rad_per_s: float = 1.0e-3
    # How far the arm presses back into each contact it has located (its point fixed), along the
    # contact's normal as the torques give it, m, to measure the object's stiffness (0: it only holds).
    press_back_m: float = 0.0
    # Free motion instead of a hold: each joint's set point swings about the hold pose,
    # amplitude_j sin(2 pi t / period_j), degrees and seconds, one per joint (empty: it holds).
    # Its peak rate is 2 pi amplitude / period.
    motion_amplitude_deg: typing.List[float] = dataclasses.field(default_factory=list)
    motion_period_s: typing.List[float] = dataclasses.field(default_factory=list)
    # The pushes, in any order (none only in free motion).
    pushes: typing.List[PushSpec] = dataclasses.field(default_factory=lambda: [PushSpec()])
    # Sample period of the logs, seconds.
    log_period_s: float = 0.001


def check_contact_isolation_spec(spec: ContactIsolationSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check; ScenarioError naming the key."""
    from tactile_drake.arms import arm_description

    name = "isolation"
    check_lengths(spec, name, ("hold_pose_deg", "stiffness_nm_per_rad", "damping_nm_s_per_rad"), num_joints)
    for key in ("model_mass_error", "model_com_error"):
        if getattr(spec, key):
            check_lengths(spec, name, (key,), num_joints)
            if min(getattr(spec, key)) <= -1.0:
                raise ScenarioError(f"{name}.{key}: each fraction must be over -1, got {getattr(spec, key)}")
    if not 0.0 <= spec.press_back_m <= 0.02:
        raise ScenarioError(f"{name}.press_back_m: 0 (no press) up to 0.02 m, got {spec.press_back_m}")
    check_positive(spec, name, ("observer_gain_per_s", "angle_resolution_rad", "velocity_resolution_rad_per_s", "log_period_s"))
    if not spec.observer_gain_per_s * scenario.sensor.period_s < 1.0:
        raise ScenarioError(f"{name}.observer_gain_per_s: K T must stay under 1 at the sensors' period, got {spec.observer_gain_per_s * scenario.sensor.period_s:g}")
    if spec.motion_amplitude_deg or spec.motion_period_s:
        check_lengths(spec, name, ("motion_amplitude_deg", "motion_period_s"), num_joints)
        if min(spec.motion_period_s) <= 0:
            raise ScenarioError(f"{name}.motion_period_s: each period must be positive, got {spec.motion_period_s}")
        if spec.press_back_m > 0:
            raise ScenarioError(f"{name}.press_back_m: the arm presses back from a hold, not in free motion (motion_amplitude_deg)")
    elif not spec.pushes:
        raise ScenarioError(f"{name}.pushes: at least one push (or free motion: motion_amplitude_deg)")
    links = arm_description(scenario.arm).contact_links
    for i, push in enumerate(spec.pushes):
        where = f"{name}.pushes[{i}]"
        if push.link not in links:
            raise ScenarioError(f"{where}.link: {push.link!r} is not a link of {scenario.arm}; expected one of {', '.join(links)}")
        if len(push.point_m) != 3 or len(push.direction) != 3:
            raise ScenarioError(f"{where}: point_m and direction are [x, y, z]")
        if not sum(d * d for d in push.direction) > 0:
            raise ScenarioError(f"{where}.direction: must not be zero")
        check_positive(push, where, ("duration_s", "press_m", "approach_m", "ramp_s", "radius_m", "stiffness_n_per_m"))
        if not 2 * push.ramp_s < push.duration_s:
            raise ScenarioError(f"{where}.ramp_s: the ramps in and out must fit in duration_s")
        if not (0 <= push.start_s and push.start_s + push.duration_s <= scenario.duration_s):
            raise ScenarioError(f"{where}: the push must lie within the run (0 to duration_s)")
    if scenario.objects:
        raise ScenarioError("objects: the contact_isolation task's objects are its pushers (isolation.pushes)")
