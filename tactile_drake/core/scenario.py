"""The typed YAML scenario's common part (its schema: the dataclasses below, an object's in
`world/object_spec.py`, the plant's and the simulator's Drake configs) and its checks. Each
task's own section (`press:`, `avoidance:`, ...) is its task's spec type, in `tasks/`; a file is
read whole by `tasks/scenario_file.py`.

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
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from tactile_drake.arms import arm_description, arm_names
from tactile_drake.arms.model_file import ArmModelSpec
from tactile_drake.hardware.sensor_faults import FAULT_KINDS
from tactile_drake.world.object_spec import CustomMaterial, ObjectSpec, resolve_material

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
class Scenario:
    # The arm (tactile_drake/arms/): tsetserukou | wam | planar3 | planar4 | panda, or the
    # name of the arm that `arm_model` describes.
    arm: str = "tsetserukou"
    # An arm of your own, by its model file (arms/model_file.py): registered under `arm`.
    arm_model: typing.Optional[ArmModelSpec] = None
    # The task (tactile_drake/tasks/): press | stiffness_probe | tactile_avoidance |
    # minimum_impedance | extended_impedance.
    task: str = "press"
    # Simulated time, seconds.
    duration_s: float = 6.0
    # Seed of the sensors' noise.
    seed: int = 0
    # The plant (Drake's MultibodyPlantConfig: time_step in s, contact_model,
    # discrete_contact_approximation, ...); what it does not give is the arm's default
    # (`ArmDescription.default_plant_config`: 1 ms, hydroelastic with fallback, SAP).
    plant_config: MultibodyPlantConfig = dataclasses.field(default_factory=MultibodyPlantConfig)
    # The simulator (Drake's SimulatorConfig; target_realtime_rate 0: as fast as it goes).
    simulator_config: SimulatorConfig = dataclasses.field(default_factory=SimulatorConfig)
    # Multiplies the hydroelastic mesh resolution hint of the arm's links (2 mm) and of every
    # object (10 mm): above 1 is coarser and faster, below 1 finer.
    contact_resolution_scale: float = 1.0
    # The objects in the world.
    objects: typing.List[ObjectSpec] = dataclasses.field(default_factory=list)
    # The torque sensor and encoder model.
    sensor: SensorSpec = dataclasses.field(default_factory=SensorSpec)
    # The rate of the perception that fits and locates (the contact estimator and the
    # contact-point locator), Hz: the sensors' rate divided by a whole number. Contact detection
    # (the observers), the fault monitor and control run at the sensors' rate. The default is the
    # sensors' 1 kHz: the force loop reads the estimator's running contact, and at 500 Hz two
    # full-tier tests fail (docs/performance.md says why, system by system).
    perception_rate_hz: float = 1000.0
    # Sensor faults to inject (none by default), each from its start time to the end of the run.
    faults: typing.List[FaultSpec] = dataclasses.field(default_factory=list)
    # The task's own section, of its task's spec type (`Task.spec_type`; the YAML key is
    # `Task.section`). Filled in by the loader, never written as `spec:` in a file.
    spec: typing.Any = None

    def with_plant_config(self, **changes) -> "Scenario":
        """A copy of this scenario whose plant config has `changes` (time_step=..., say)."""
        fields = {f.name: getattr(self.plant_config, f.name) for f in MultibodyPlantConfig.__fields__}
        return dataclasses.replace(self, plant_config=MultibodyPlantConfig(**{**fields, **changes}))


def _type_name(t) -> str:
    return getattr(t, "__name__", str(t))


def _field_types(schema) -> dict:
    """name -> type of a dataclass's fields or of a Drake config struct's (`__fields__`)."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {name: hints[name] for name in hints if name != "spec"}
    return {field.name: field.type for field in schema.__fields__}


def check_schema(value, schema, path: str) -> None:
    """Raises ScenarioError naming `path` where raw YAML `value` does not fit type `schema`."""
    origin = typing.get_origin(schema)
    if dataclasses.is_dataclass(schema) or hasattr(schema, "__fields__"):
        if not isinstance(value, dict):
            raise ScenarioError(f"{path or 'scenario'}: expected a mapping, got {value!r}")
        hints = _field_types(schema)
        for key, item in value.items():
            # A key with a line break or other unprintable text is quoted: the error stays one line.
            shown = str(key) if isinstance(key, str) and key.isprintable() and key else repr(key)
            where = f"{path}.{shown}" if path else shown
            if key not in hints:
                raise ScenarioError(
                    f"{where}: unknown key; expected one of {', '.join(hints)}"
                )
            check_schema(item, hints[key], where)
    elif origin is typing.Union and type(None) in typing.get_args(schema):  # Optional: unset or its type
        if value is not None:
            (inner,) = [t for t in typing.get_args(schema) if t is not type(None)]
            check_schema(value, inner, path)
    elif origin is typing.Union:
        options = typing.get_args(schema)
        if isinstance(value, dict):
            (dataclass_type,) = [t for t in options if dataclasses.is_dataclass(t)]
            check_schema(value, dataclass_type, path)
        elif not isinstance(value, str):
            raise ScenarioError(f"{path}: expected a name or a mapping, got {value!r}")
    elif origin is dict:
        key_type, item_type = typing.get_args(schema)
        if not isinstance(value, dict):
            raise ScenarioError(f"{path}: expected a mapping, got {value!r}")
        for key, item in value.items():
            check_schema(key, key_type, f"{path} (a key)")
            check_schema(item, item_type, f"{path}.{key}")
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


def check_lengths(section, name: str, keys, n: int) -> None:
    """ScenarioError unless each of `keys` of `section` holds `n` numbers (one per joint)."""
    for key in keys:
        value = getattr(section, key)
        if len(value) != n:
            raise ScenarioError(f"{name}.{key}: expected {n} numbers (one per joint of the arm), got {value}")


def check_positive(section, name: str, keys) -> None:
    """ScenarioError unless each of `keys` of `section` is positive."""
    for key in keys:
        if not getattr(section, key) > 0:
            raise ScenarioError(f"{name}.{key}: must be positive, got {getattr(section, key)!r}")


def check_one_of(value, name: str, options) -> None:
    """ScenarioError unless `value` is one of `options`."""
    if value not in options:
        raise ScenarioError(f"{name}: unknown value {value!r}; expected one of {', '.join(options)}")


def check_arm_name(name) -> None:
    """ScenarioError unless `name` is a registered arm."""
    if name not in arm_names():
        raise ScenarioError(f"arm: unknown arm {name!r}; available: {', '.join(arm_names())} (or describe your own in arm_model:)")


def perception_period_s(scenario: Scenario) -> float:
    """The perception systems' sample period, s: 1 / perception_rate_hz, checked to be a whole
    number of sensor periods (each perception sample then reads one sensor sample). Raises
    ScenarioError."""
    rate, sensor_period = scenario.perception_rate_hz, scenario.sensor.period_s
    if not rate > 0:
        raise ScenarioError(f"perception_rate_hz: must be positive, got {rate!r}")
    ticks = 1.0 / (rate * sensor_period)
    if ticks < 1.0 - 1e-9 or abs(ticks - round(ticks)) > 1e-6:
        raise ScenarioError(
            f"perception_rate_hz: must be the sensors' rate ({1.0 / sensor_period:g} Hz) divided by a whole number, got {rate!r}"
        )
    return round(ticks) * sensor_period


def validate_common(scenario: Scenario) -> Scenario:
    """Checks what the types alone do not of the part every scenario has: names, lengths, signs,
    the plant's step and the faults. Raises ScenarioError. (The task's section is its task's to
    check: `tasks/scenario_file.py`.)"""
    check_arm_name(scenario.arm)
    for key in ("duration_s", "contact_resolution_scale"):
        if not getattr(scenario, key) > 0:
            raise ScenarioError(f"{key}: must be positive, got {getattr(scenario, key)!r}")
    if not scenario.plant_config.time_step > 0:
        raise ScenarioError(f"plant_config.time_step: must be positive (a discrete plant), got {scenario.plant_config.time_step!r}")
    perception_period_s(scenario)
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
            suffix = ""
            if isinstance(obj.material, CustomMaterial):
                suffix = ".stiffness_n_per_m" if math.isnan(obj.material.youngs_modulus_pa) else ".youngs_modulus_pa"
            raise ScenarioError(f"{where}.material{suffix}: {e}") from None
    if not 0 < scenario.sensor.period_s <= 0.01:
        raise ScenarioError("sensor.period_s: must be in (0, 0.01] s")
    if not 0 <= scenario.sensor.quantization_bits <= 32:
        raise ScenarioError(f"sensor.quantization_bits: expected 0 (off) to 32 bits, got {scenario.sensor.quantization_bits}")
    _validate_faults(scenario)
    return scenario


def _validate_faults(scenario: Scenario) -> None:
    """Each fault's kind, joint, start and its own field."""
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


def parse_scenario_text(text: str, source: str = "scenario") -> dict:
    """The raw YAML mapping of a scenario's text; ScenarioError (one line) for text that is not
    YAML or holds nothing."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: not valid YAML: {str(e).splitlines()[0]}") from None
    if raw is None:
        raise ScenarioError(f"{source}: empty (nothing but comments or blank lines); expected a YAML scenario with at least arm and task")
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: expected a mapping with at least arm and task, got {raw!r}")
    return raw


def load_typed(raw: dict, schema, source: str, defaults=None):
    """`raw` (checked by `check_schema`) loaded as `schema` through yaml_load_typed, over
    `defaults` where given; ScenarioError (one line) for what the loader refuses."""
    for obj in raw.get("objects") or []:
        if isinstance(obj.get("material"), dict):
            obj["material"] = _Tagged(obj["material"])
    try:
        return yaml_load_typed(schema=schema, data=yaml.safe_dump(raw), defaults=defaults, allow_schema_with_no_yaml=True)
    except (RuntimeError, ValueError) as e:
        raise ScenarioError(f"{source}: {str(e).splitlines()[0]}") from None


def load_common(raw: dict, source: str = "scenario") -> Scenario:
    """The common part of a scenario from its raw mapping (without the task's section), the
    arm's plant defaults under what `plant_config` gives; checked (`validate_common`). An
    `arm_model:` arm is registered before (`tasks.scenario_file.register_model_file_arm`)."""
    check_schema(raw, Scenario, "")
    arm = raw.get("arm", Scenario.arm)
    check_arm_name(arm)
    defaults = Scenario(arm=arm, plant_config=arm_description(arm).default_plant_config())
    return validate_common(load_typed(raw, Scenario, source, defaults))


def read_scenario_text(path) -> str:
    """A scenario file's text: ScenarioError (one line, naming the file) for one that cannot be
    read, is not UTF-8 text or is empty."""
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
    return text
