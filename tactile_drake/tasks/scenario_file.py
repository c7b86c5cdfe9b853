"""A scenario file read whole: the common part (`core/scenario.py`) and the section of its task,
typed by the task's own spec type (`Task.spec_type`, the `<task>_spec.py` modules) and checked by
the task (`Task.check_spec`).

A scenario holds the section of its own task only: another task's section is a one-line error
that names both tasks. So is a file in the old form, which named the plant's step `time_step_s`
at the top level and the planar wall's contact in its task's section; the error says where the
key has moved.
"""

from tactile_drake.arms import arm_description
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
