"""A scenario file read whole: its own arm where it describes one (`arm_model:`, registered
first: `register_model_file_arm`), the common part (`core/scenario.py`) and the section of its
task, typed by the task's own spec type (`Task.spec_type`, the `<task>_spec.py` modules) and
checked by the task (`Task.check_spec`).

A scenario holds the section of its own task only: another task's section is a one-line error
that names both tasks. So is a file in the old form, which named the plant's step `time_step_s`
at the top level and the planar wall's contact in its task's section; the error says where the
key has moved.
"""

import dataclasses
from pathlib import Path

from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import BUILT_IN_ARMS, arm_description, register_arm, unregister_arm
from tactile_drake.arms.model_file import ArmModelSpec, model_file_description
from tactile_drake.arms.parse import arm_model_plant, parse_model_file
from tactile_drake.core.scenario import (
    Scenario,
    ScenarioError,
    check_schema,
    load_common,
    load_typed,
    parse_scenario_text,
    read_scenario_text,
)
from tactile_drake.tasks import TASK_NAMES, all_tasks, arms_phrase, runs_on, task

# Keys of the old form, and where each has moved.
MOVED_KEYS = {
    "time_step_s": "moved to plant_config.time_step (the plant's MultibodyPlantConfig, s)",
}
MOVED_SECTION_KEYS = {
    ("extended_impedance", "contact_model"): "moved to plant_config.contact_model (point | hydroelastic_with_fallback)",
}


def _check_old_form(raw: dict, section: str) -> None:
    for key, where in MOVED_KEYS.items():
        if key in raw:
            raise ScenarioError(f"{key}: {where}")
    for (name, key), where in MOVED_SECTION_KEYS.items():
        if name == section and isinstance(raw.get(section), dict) and key in raw[section]:
            raise ScenarioError(f"{section}.{key}: {where}")


def register_model_file_arm(name, raw_model: dict, source: str) -> None:
    """Registers the arm a scenario's `arm_model:` section describes under the scenario's `arm:`
    name, its relative paths from the scenario file's folder (the working folder for a scenario
    given as text); ScenarioError naming the key. Its model file is parsed here, so that a joint
    or a body it does not have is refused before the run, and only an arm that passes every check
    is registered."""
    if not isinstance(name, str) or not name:
        raise ScenarioError("arm: name the arm that arm_model describes")
    check_schema(raw_model, ArmModelSpec, "arm_model")
    spec = load_typed(raw_model, ArmModelSpec, f"{source}: arm_model")
    base_dir = Path(source).resolve().parent if Path(source).is_file() else Path.cwd()
    if name in BUILT_IN_ARMS:
        raise ScenarioError(f"arm: {name!r} is a built-in arm; name the arm that arm_model describes another way")
    try:
        description = model_file_description(name, spec, base_dir)
    except ValueError as e:
        key, message = str(e).split(": ", 1)
        raise ScenarioError(f"arm_model.{key}: {message}") from None
    plant = MultibodyPlant(0.0)
    try:
        instance = parse_model_file(plant, description)
    except Exception as e:  # the parser's own message names the file and the element
        raise ScenarioError(f"arm_model.model: Drake cannot parse it: {str(e).splitlines()[0]}") from None
    bodies = {plant.get_body(b).name() for b in plant.GetBodyIndices(instance)}
    joints = {plant.get_joint(j).name() for j in plant.GetJointIndices(instance)}
    for key, names, have in (("joints", spec.joints, joints), ("welded_joints", spec.welded_joints, joints), ("contact_links", spec.contact_links, bodies)):
        missing = [n for n in names if n not in have]
        if missing:
            raise ScenarioError(f"arm_model.{key}: {', '.join(missing)} not in the model (it has {', '.join(sorted(have))})")
    if not plant.HasFrameNamed(spec.base_frame, instance):
        raise ScenarioError(f"arm_model.base_frame: no frame {spec.base_frame!r} in the model")
    if not spec.contact_links:
        description = dataclasses.replace(description, contact_links=tuple(plant.GetJointByName(j, instance).child_body().name() for j in spec.joints))
    register_arm(description)
    try:
        arm_model_plant(name)
    except Exception as e:
        unregister_arm(name)  # what cannot be built is not left in the registry
        raise ScenarioError(f"arm_model: Drake cannot build the arm: {str(e).splitlines()[0]}") from None


def _task_of(raw: dict):
    name = raw.get("task", Scenario.task)
    if name not in TASK_NAMES:
        raise ScenarioError(f"task: unknown task {name!r}; available: {', '.join(TASK_NAMES)}")
    return task(name)


def load_scenario_text(text: str, source: str = "scenario") -> Scenario:
    """Parses and checks a scenario from YAML text; ScenarioError (one line) naming the key."""
    raw = parse_scenario_text(text, source)
    own = _task_of(raw)
    _check_old_form(raw, own.section)
    for other in all_tasks():
        if other.name != own.name and other.section in raw:
            raise ScenarioError(
                f"{other.section}: the {other.name} task's section, in a scenario of the {own.name} task "
                f"(a scenario holds its own task's section only: {own.section})"
            )
    section = raw.pop(own.section, None) or {}
    check_schema(section, own.spec_type, own.section)
    if raw.get("arm_model") is not None:
        register_model_file_arm(raw.get("arm", Scenario.arm), raw["arm_model"], source)
    scenario = load_common(raw, source)
    if not runs_on(own, scenario):
        raise ScenarioError(f"arm: the {own.name} task runs on {arms_phrase(own)}, not {scenario.arm}")
    if scenario.faults and not own.monitors_faults:
        monitored = ", ".join(t.name for t in all_tasks() if t.monitors_faults)
        raise ScenarioError(f"faults: injected on the tasks {monitored} (the elastic arm's torque sensors and encoders), not {own.name}")
    scenario.spec = load_typed(section, own.spec_type, f"{source}: {own.section}")
    own.check_spec(scenario.spec, scenario, arm_description(scenario.arm).num_joints)
    return scenario


def load_scenario(path) -> Scenario:
    """Loads and checks a scenario file: ScenarioError (one line, naming the file) for one that
    cannot be read, is not UTF-8 text, is empty, or does not fit the schema."""
    return load_scenario_text(read_scenario_text(path), str(path))
