"""The typed YAML scenario (its schema: the dataclasses below, and an object's in
`world/object_spec.py`) and its validation.

Loading goes through `pydrake.common.yaml.yaml_load_typed`; before that, `check_schema` walks the
raw YAML against the dataclasses so that a bad key or value is reported by its path
(`objects[0].material.stiffness_n_per_m`) in one line.
"""

import dataclasses
import math
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from tactile_drake.arms import ARM_NAMES, arm_description
from tactile_drake.hardware.sensor_faults import FAULT_KINDS
from tactile_drake.world.object_spec import CustomMaterial, ObjectSpec, resolve_material

# The scenario's `task:` values, each a module under tasks/ that the registry loads by this name.
TASK_NAMES = ("press", "stiffness_probe", "tactile_avoidance", "minimum_impedance", "extended_impedance")
SHAPES = ("box", "cylinder", "sphere", "table")



class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the offending key."""


@dataclasses.dataclass
class SensorSpec:
    # Non-linearity: maximum deviation from the best-fit line, fraction of full scale.
    nonlinearity_fraction_of_full_scale: float = 0.025
    # Standard deviation of white noise, fraction of full scale.
    noise_fraction_of_full_scale: float = 0.0005
    # ADC bits over [-full scale, full scale]; 0 turns quantisation off.
    quantization_bits: int = 12
    # Whether readings clip at full scale.
    saturate: bool = True
    # Sample period of the torque sensors and encoders, seconds.
    period_s: float = 0.001
    # Whether perception reads the torques through each sensor's bench calibration curve (the
    # seed's weights on a lever, fitted as a curve: sensor_model.calibration_curve), which takes
    # out the sensor's fixed non-linearity; false reads them on the best-fit line alone, the
    # rated deviation left in.
    calibration_curve: bool = True


@dataclasses.dataclass
class FaultSpec:
    # stuck (the torque sensor holds its last reading) | zero (it reads 0) | bias_drift (a bias
    # grows at `drift_rate_nm_per_s`) | noise (its noise becomes `noise_factor` times its rating)
    # | encoder_stop (the motor encoder holds its last angle) | dropped (a fraction
    # `drop_fraction` of the samples is lost, the last one held) | saturation (the reading goes
    # to full scale, with the sign it had).
    kind: str = "stuck"
    # The joint whose sensor fails, 0-based (0 the shoulder, 3 the elbow of tsetserukou).
    joint: int = 0
    # When the fault begins, seconds from the start of the run (after the sensors' first sample).
    start_s: float = 0.0
    # bias_drift: how fast the bias grows (either sign), N m per second.
    drift_rate_nm_per_s: float = 1.0
    # noise: the noise's standard deviation as a multiple of the sensor's rating.
    noise_factor: float = 10.0
    # dropped: the fraction of samples lost, in (0, 1]; which ones is seeded by the scenario's seed.
    drop_fraction: float = 0.5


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


@dataclasses.dataclass
class MinimumImpedanceSpec:
    # sinusoid (seed 001 Fig. 3a) | quadrant (Fig. 3b) | probing (Figs. 5-6: down, up, step out).
    experiment: str = "sinusoid"
    # minimum_impedance (eq. 3.6) | inverse_dynamics (Drake's InverseDynamicsController on the
    # exact model) | joint_pd (joint PD with gravity compensation on the identified model).
    controller: str = "minimum_impedance"
    # The impedance's stiffness K and damping B (diagonal), N/m and N s/m.
    stiffness_n_per_m: float = 5.0
    damping_n_s_per_m: float = 1.5
    # Whether the law feeds the target's acceleration forward (H J^-1 Xdd_o; eq. 3.3 has none).
    acceleration_feedforward: bool = True
    # The friction feed-forward's rates: desired (J^-1 Xd_o) | measured (the encoders') | none.
    friction_feedforward: str = "desired"
    # The controller's model: identified (noise-free recordings) | identified_noisy | true.
    model: str = "identified"
    # The inverse_dynamics controller's natural frequency (critically damped), rad/s.
    natural_frequency_rad_per_s: float = 20.0
    # The joint_pd controller's gains per controlled joint (yaw, pitch, elbow), N m/rad, N m s/rad.
    joint_pd_stiffness_nm_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [300.0, 300.0, 100.0])
    joint_pd_damping_nm_s_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [30.0, 30.0, 10.0])
    # The probing's descent (and ascent) time, s: its peak speed is 1.875 x 0.10 m / down_s.
    probe_down_s: float = 1.0
    # The plant's Coulomb friction with stiction (the seed's S); false leaves viscous only.
    stiction: bool = True


@dataclasses.dataclass
class ExtendedImpedanceSpec:
    # The law: idic (eqs. 28-29, W = H) | general (eq. 23, full Lambda_E) | operational_space
    # (tip impedance only, no null-space control).
    controller: str = "idic"
    # The joint-space metric W of the null-space split: inertia (W = H) | identity (W = I).
    weighting: str = "inertia"
    # The wall's contact: point (the seed's linear spring f = K_e delta, no dissipation, no
    # friction) | hydroelastic (a compliant wall, its stiffness near 56 N calibrated to K_e).
    contact_model: str = "point"
    # K_e, the wall's contact stiffness, N/m.
    contact_stiffness_n_per_m: float = 200000.0
    # Where the tip point (the tip sphere's centre) meets the wall's surface, x in metres.
    wall_x_m: float = 0.65
    # Sample period of the controller, the encoders and the wrist sensor, seconds (250 Hz).
    control_period_s: float = 0.004
    # Force scaling factor alpha (eq. 20), dimensionless.
    alpha: float = 0.8
    # B_d = this times I_2, N s/m.
    damping_n_s_per_m: float = 60.0
    # K_d = this times I_2, N/m.
    stiffness_n_per_m: float = 900.0
    # kappa in x_Nd' = kappa Lambda_N^-1 V^T grad m, kg m^2 per s per (m^2/rad) (rad/s of
    # self-motion per unit of Lambda_N^-1 V^T grad m).
    kappa: float = 100.0
    # beta_N, the null velocity gain (B_N = beta_N Lambda_N), 1/s.
    beta_n_per_s: float = 20.0
    # Centre of the circle, [x, y] metres.
    circle_center_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.45, 0.0])
    # Its radius, metres.
    circle_radius_m: float = 0.25
    # Where on the circle the turn starts and ends, degrees from +x (180: x(0) = (0.2, 0) m).
    start_angle_deg: float = 180.0
    # counterclockwise (seen from +z; from (0.2, 0) first towards -y) | clockwise.
    direction: str = "counterclockwise"
    # Duration of the turn (fifth-order time scaling), seconds.
    turn_duration_s: float = 6.0
    # Then a straight move (same scaling) to the dwell point over this long, seconds.
    move_duration_s: float = 1.5
    # The dwell point x_d, [x, y] metres, held to the end of the run.
    dwell_point_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.70, 0.0])
    # The steady force is the mean over this last part of the run, seconds.
    dwell_average_s: float = 1.0
    # The guess the initial configuration's manipulability climb starts from (one per joint), degrees.
    initial_guess_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 120.0, 90.0])
    # The null-motion jump at impact is measured over this long after the first contact, seconds.
    impact_window_s: float = 0.1
    # Wrist sensor noise, standard deviation per axis: force in N, torque in N m.
    force_noise_n: float = 0.05
    torque_noise_nm: float = 0.0025
    # Encoder resolution (2^20 counts a turn) in rad and the drives' rate resolution in rad/s.
    angle_resolution_rad: float = 6.0e-6
    velocity_resolution_rad_per_s: float = 1.0e-4
    # Sample period of the logs, seconds (a multiple of time_step_s resolves the impact).
    log_period_s: float = 0.0004


@dataclasses.dataclass
class Scenario:
    # The arm (tactile_drake/arms/): tsetserukou | wam | planar3.
    arm: str = "tsetserukou"
    # The task (tactile_drake/tasks/): press | stiffness_probe | tactile_avoidance |
    # minimum_impedance | extended_impedance.
    task: str = "press"
    # Simulated time, seconds.
    duration_s: float = 6.0
    # Seed of the sensors' noise.
    seed: int = 0
    # Time step of the discrete plant, seconds.
    time_step_s: float = 0.001
    # Multiplies the hydroelastic mesh resolution hint of the arm's links (2 mm) and of every
    # object (10 mm): above 1 is coarser and faster, below 1 finer.
    contact_resolution_scale: float = 1.0
    # The objects in the world.
    objects: typing.List[ObjectSpec] = dataclasses.field(default_factory=list)
    # The torque sensor and encoder model.
    sensor: SensorSpec = dataclasses.field(default_factory=SensorSpec)
    # The press task.
    press: PressSpec = dataclasses.field(default_factory=PressSpec)
    # The stiffness_probe task.
    probe: ProbeSpec = dataclasses.field(default_factory=ProbeSpec)
    # The tactile_avoidance task.
    avoidance: AvoidanceSpec = dataclasses.field(default_factory=AvoidanceSpec)
    # The minimum_impedance task (arm wam).
    minimum_impedance: MinimumImpedanceSpec = dataclasses.field(default_factory=MinimumImpedanceSpec)
    # The extended_impedance task (seed 002).
    extended_impedance: ExtendedImpedanceSpec = dataclasses.field(default_factory=ExtendedImpedanceSpec)
    # Sensor faults to inject (none by default), each from its start time to the end of the run.
    faults: typing.List[FaultSpec] = dataclasses.field(default_factory=list)


def _type_name(t) -> str:
    return getattr(t, "__name__", str(t))


def check_schema(value, schema, path: str) -> None:
    """Raises ScenarioError naming `path` where raw YAML `value` does not fit type `schema`."""
    origin = typing.get_origin(schema)
    if dataclasses.is_dataclass(schema):
        if not isinstance(value, dict):
            raise ScenarioError(f"{path or 'scenario'}: expected a mapping, got {value!r}")
        hints = typing.get_type_hints(schema)
        for key, item in value.items():
            # A key with a line break or other unprintable text is quoted: the error stays one line.
            shown = str(key) if isinstance(key, str) and key.isprintable() and key else repr(key)
            where = f"{path}.{shown}" if path else shown
            if key not in hints:
                raise ScenarioError(
                    f"{where}: unknown key; expected one of {', '.join(hints)}"
                )
            check_schema(item, hints[key], where)
    elif origin is typing.Union:
        options = typing.get_args(schema)
        if isinstance(value, dict):
            (dataclass_type,) = [t for t in options if dataclasses.is_dataclass(t)]
            check_schema(value, dataclass_type, path)
        elif not isinstance(value, str):
            raise ScenarioError(f"{path}: expected a name or a mapping, got {value!r}")
    elif origin is list:
        (item_type,) = typing.get_args(schema)
        if not isinstance(value, list):
            raise ScenarioError(f"{path}: expected a list, got {value!r}")
        for i, item in enumerate(value):
            check_schema(item, item_type, f"{path}[{i}]")
    elif schema is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{path}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ScenarioError(f"{path}: expected a finite number, got {value!r}")
    elif schema is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{path}: expected an integer, got {value!r}")
    elif schema is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{path}: expected true or false, got {value!r}")
    elif schema is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{path}: expected a string, got {value!r}")
    else:
        raise TypeError(f"check_schema: unsupported type {_type_name(schema)} at {path}")


class _Tagged(dict):
    """A mapping that YAML writes with a `!CustomMaterial` tag, as yaml_load_typed wants it."""


yaml.SafeDumper.add_representer(
    _Tagged, lambda dumper, data: dumper.represent_mapping("!CustomMaterial", dict(data))
)

_SIZE_LENGTHS = {"box": 3, "table": 3, "cylinder": 2, "sphere": 1}


def _check_lengths(section, name: str, keys, n: int) -> None:
    for key in keys:
        value = getattr(section, key)
        if len(value) != n:
            raise ScenarioError(f"{name}.{key}: expected {n} numbers (one per joint of the arm), got {value}")


def _check_positive(section, name: str, keys) -> None:
    for key in keys:
        if not getattr(section, key) > 0:
            raise ScenarioError(f"{name}.{key}: must be positive, got {getattr(section, key)!r}")


def validate(scenario: Scenario) -> Scenario:
    """Checks what the types alone do not: names, lengths (per-joint lists against the arm's
    joint count), signs; and the section of the scenario's task. Raises ScenarioError."""
    if scenario.arm not in ARM_NAMES:
        raise ScenarioError(f"arm: unknown arm {scenario.arm!r}; available: {', '.join(ARM_NAMES)}")
    if scenario.task not in TASK_NAMES:
        raise ScenarioError(f"task: unknown task {scenario.task!r}; available: {', '.join(TASK_NAMES)}")
    for key in ("duration_s", "time_step_s", "contact_resolution_scale"):
        if not getattr(scenario, key) > 0:
            raise ScenarioError(f"{key}: must be positive, got {getattr(scenario, key)!r}")
    names = set()
    for i, obj in enumerate(scenario.objects):
        where = f"objects[{i}]"
        if obj.name in names:
            raise ScenarioError(f"{where}.name: {obj.name!r} is used twice")
        names.add(obj.name)
        if obj.shape not in SHAPES:
            raise ScenarioError(
                f"{where}.shape: unknown shape {obj.shape!r}; expected {', '.join(SHAPES)}"
            )
        if len(obj.size_m) != _SIZE_LENGTHS[obj.shape] or min(obj.size_m) <= 0:
            raise ScenarioError(
                f"{where}.size_m: a {obj.shape} needs {_SIZE_LENGTHS[obj.shape]} positive "
                f"lengths, got {obj.size_m}"
            )
        for key in ("position_m", "rpy_deg"):
            if len(getattr(obj, key)) != 3:
                raise ScenarioError(f"{where}.{key}: expected 3 numbers, got {getattr(obj, key)}")
        try:
            resolve_material(obj.material)
        except ValueError as e:
            suffix = ".stiffness_n_per_m" if isinstance(obj.material, CustomMaterial) else ""
            raise ScenarioError(f"{where}.material{suffix}: {e}") from None
    if not 0 < scenario.sensor.period_s <= 0.01:
        raise ScenarioError("sensor.period_s: must be in (0, 0.01] s")
    if not 0 <= scenario.sensor.quantization_bits <= 32:
        raise ScenarioError(f"sensor.quantization_bits: expected 0 (off) to 32 bits, got {scenario.sensor.quantization_bits}")
    _SECTION_CHECKS[scenario.task](scenario, arm_description(scenario.arm).num_joints)
    _validate_faults(scenario)
    return scenario


# The tasks whose diagrams carry the fault injection and the fault monitor.
FAULT_TASKS = ("press", "stiffness_probe", "tactile_avoidance")


def _validate_faults(scenario: Scenario) -> None:
    """Each fault's kind, joint, start and its own field; faults only where a monitor watches."""
    if scenario.faults and scenario.task not in FAULT_TASKS:
        raise ScenarioError(f"faults: injected on the tasks {', '.join(FAULT_TASKS)} (the elastic arm's torque sensors and encoders), not {scenario.task}")
    num_joints = arm_description(scenario.arm).num_joints
    for i, fault in enumerate(scenario.faults):
        where = f"faults[{i}]"
        if fault.kind not in FAULT_KINDS:
            raise ScenarioError(f"{where}.kind: unknown fault {fault.kind!r}; expected one of {', '.join(FAULT_KINDS)}")
        if not 0 <= fault.joint < num_joints:
            raise ScenarioError(f"{where}.joint: the arm {scenario.arm} has joints 0 to {num_joints - 1}, got {fault.joint}")
        if not fault.start_s >= scenario.sensor.period_s:
            raise ScenarioError(f"{where}.start_s: must be at least one sensor period ({scenario.sensor.period_s} s: a fault begins after the first sample), got {fault.start_s!r}")
        if fault.kind == "bias_drift" and fault.drift_rate_nm_per_s == 0:
            raise ScenarioError(f"{where}.drift_rate_nm_per_s: a bias drift needs a non-zero rate")
        if fault.kind == "noise" and not fault.noise_factor > 1:
            raise ScenarioError(f"{where}.noise_factor: must be over 1 (times the sensor's rated noise), got {fault.noise_factor!r}")
        if fault.kind == "dropped" and not 0 < fault.drop_fraction <= 1:
            raise ScenarioError(f"{where}.drop_fraction: must be in (0, 1], got {fault.drop_fraction!r}")


def _validate_press(scenario: Scenario, num_joints: int) -> None:
    press = scenario.press
    _check_lengths(press, "press", ("start_angles_deg", "approach_velocity_deg_per_s"), num_joints)
    _check_positive(press, "press", ("force_setpoint_n", "contact_lever_m", "contact_threshold_nm"))
    if not press.force_setpoint_n <= 10.0:
        raise ScenarioError("press.force_setpoint_n: at most 10 N keeps the forearm safe")
    if not any(press.approach_velocity_deg_per_s):
        raise ScenarioError("press.approach_velocity_deg_per_s: at least one joint must move")


def _validate_probe(scenario: Scenario, num_joints: int) -> None:
    probe = scenario.probe
    _check_lengths(probe, "probe", ("start_angles_deg", "velocity_deg_per_s", "amplitude_deg", "slide_velocity_deg_per_s"), num_joints)
    if probe.motion not in ("constant_velocity", "sinusoid"):
        raise ScenarioError(f"probe.motion: unknown motion {probe.motion!r}; expected constant_velocity or sinusoid")
    if probe.motion == "constant_velocity" and not any(probe.velocity_deg_per_s):
        raise ScenarioError("probe.velocity_deg_per_s: at least one joint must move")
    if not 0 < probe.slide_force_n <= 10.0:
        raise ScenarioError(f"probe.slide_force_n: must be in (0, 10] N, got {probe.slide_force_n!r}")
    _check_positive(probe, "probe", ("period_s", "safety_torque_nm"))
    if not probe.arm_stiffness_scale > 0:
        raise ScenarioError("probe.arm_stiffness_scale: must be positive (1: the arm model's k_r)")


def _validate_avoidance(scenario: Scenario, num_joints: int) -> None:
    avoidance = scenario.avoidance
    _check_lengths(avoidance, "avoidance", ("start_angles_deg", "stiffness_nm_per_rad", "inertia_kg_m2"), num_joints)
    for key in ("stiffness_nm_per_rad", "inertia_kg_m2"):
        if min(getattr(avoidance, key)) <= 0:
            raise ScenarioError(f"avoidance.{key}: must be positive, got {getattr(avoidance, key)}")
    if bool(avoidance.target_angles_deg) == bool(avoidance.target_tip_m):
        raise ScenarioError("avoidance: give the target as target_angles_deg or as target_tip_m, not both")
    if avoidance.target_angles_deg:
        _check_lengths(avoidance, "avoidance", ("target_angles_deg",), num_joints)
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
    _check_positive(avoidance, "avoidance", ("approach_speed_deg_per_s", "speed_deg_per_s", "probe_speed_deg_per_s", "target_tolerance_m"))
    if not 0 < avoidance.force_setpoint_n <= 5.0:
        raise ScenarioError(f"avoidance.force_setpoint_n: must be in (0, 5] N, got {avoidance.force_setpoint_n!r}")
    _check_positive(avoidance, "avoidance", ("arm_stiffness_scale",))


def _one_of(value, name: str, options) -> None:
    if value not in options:
        raise ScenarioError(f"{name}: unknown value {value!r}; expected one of {', '.join(options)}")


def _validate_minimum_impedance(scenario: Scenario, num_joints: int) -> None:
    spec = scenario.minimum_impedance
    _one_of(spec.experiment, "minimum_impedance.experiment", ("sinusoid", "quadrant", "probing"))
    _one_of(spec.controller, "minimum_impedance.controller", ("minimum_impedance", "inverse_dynamics", "joint_pd"))
    _one_of(spec.friction_feedforward, "minimum_impedance.friction_feedforward", ("desired", "measured", "none"))
    _one_of(spec.model, "minimum_impedance.model", ("identified", "identified_noisy", "true"))
    _check_positive(spec, "minimum_impedance", ("stiffness_n_per_m", "damping_n_s_per_m", "natural_frequency_rad_per_s", "probe_down_s"))
    _check_lengths(spec, "minimum_impedance", ("joint_pd_stiffness_nm_per_rad", "joint_pd_damping_nm_s_per_rad"), 3)


def _validate_extended_impedance(scenario: Scenario, num_joints: int) -> None:
    spec = scenario.extended_impedance
    name = "extended_impedance"
    if scenario.arm != "planar3":
        raise ScenarioError(f"arm: the extended_impedance task runs on planar3, not {scenario.arm}")
    choices = {
        "controller": ("idic", "general", "operational_space"),
        "weighting": ("inertia", "identity"),
        "contact_model": ("point", "hydroelastic"),
        "direction": ("counterclockwise", "clockwise"),
    }
    for key, allowed in choices.items():
        if getattr(spec, key) not in allowed:
            raise ScenarioError(f"{name}.{key}: unknown value {getattr(spec, key)!r}; expected {' | '.join(allowed)}")
    if spec.controller == "idic" and spec.weighting != "inertia":
        raise ScenarioError(f"{name}.weighting: the idic holds for W = H only (inertia); use controller: general for W = I")
    _check_lengths(spec, name, ("initial_guess_deg",), num_joints)
    for key in ("circle_center_m", "dwell_point_m"):
        if len(getattr(spec, key)) != 2:
            raise ScenarioError(f"{name}.{key}: expected [x, y] in metres, got {getattr(spec, key)}")
    _check_positive(spec, name, (
        "contact_stiffness_n_per_m", "control_period_s", "alpha", "damping_n_s_per_m", "stiffness_n_per_m",
        "circle_radius_m", "turn_duration_s", "move_duration_s", "dwell_average_s", "impact_window_s", "log_period_s",
    ))
    for key in ("kappa", "beta_n_per_s", "force_noise_n", "torque_noise_nm", "angle_resolution_rad", "velocity_resolution_rad_per_s"):
        if not getattr(spec, key) >= 0:
            raise ScenarioError(f"{name}.{key}: must not be negative, got {getattr(spec, key)!r}")
    if not spec.alpha <= 1.0:
        raise ScenarioError(f"{name}.alpha: the seed's stable contact needs alpha <= 1, got {spec.alpha!r}")
    if scenario.objects:
        raise ScenarioError("objects: the extended_impedance task's one object is its wall (extended_impedance.wall_x_m)")
    if not scenario.time_step_s <= spec.control_period_s / 10:
        raise ScenarioError(f"time_step_s: the plant must step at least 10 times per control period ({spec.control_period_s} s)")
    if not spec.turn_duration_s + spec.move_duration_s + spec.dwell_average_s <= scenario.duration_s:
        raise ScenarioError("duration_s: shorter than the turn, the move and the dwell's average")


# Each task's section of the scenario, checked when the scenario runs that task.
_SECTION_CHECKS = {
    "press": _validate_press,
    "stiffness_probe": _validate_probe,
    "tactile_avoidance": _validate_avoidance,
    "minimum_impedance": _validate_minimum_impedance,
    "extended_impedance": _validate_extended_impedance,
}


def load_scenario_text(text: str, source: str = "scenario") -> Scenario:
    """Parses and validates a scenario from YAML text; raises ScenarioError with the key's path."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: not valid YAML: {str(e).splitlines()[0]}") from None
    if raw is None:
        raise ScenarioError(f"{source}: empty (nothing but comments or blank lines); expected a YAML scenario with at least arm and task")
    check_schema(raw, Scenario, "")
    for obj in raw.get("objects") or []:
        if isinstance(obj.get("material"), dict):
            obj["material"] = _Tagged(obj["material"])
    try:
        scenario = yaml_load_typed(
            schema=Scenario, data=yaml.safe_dump(raw), allow_schema_with_no_yaml=True
        )
    except (RuntimeError, ValueError) as e:
        raise ScenarioError(f"{source}: {str(e).splitlines()[0]}") from None
    return validate(scenario)


def load_scenario(path) -> Scenario:
    """Loads and validates a scenario file: ScenarioError (one line, naming the file) for one that
    cannot be read, is not UTF-8 text, is empty, or does not fit the schema."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read: {e.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: not a text file (byte {e.start} is not UTF-8); expected a YAML scenario") from None
    if "\0" in text:
        raise ScenarioError(f"{path}: not a text file (it holds NUL bytes); expected a YAML scenario")
    if not text.strip():
        raise ScenarioError(f"{path}: empty file; expected a YAML scenario with at least arm and task")
    return load_scenario_text(text, str(path))
