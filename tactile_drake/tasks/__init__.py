"""The task registry: one module per task under `tactile_drake/tasks/`, each defining `TASK`.

A `Task` says which section of a scenario is its own and of what spec type, how to build the
task's diagram from a scenario, how to score a run of it, how to plot it, and which arms it runs
on. `runs.runner.run` looks the scenario's task up here and has no per-task branch, and
`scenario_file.load_scenario` reads a file's section with the task's spec type. Adding a task
means adding its module here with its spec module (`<task>_spec.py`: the section's dataclass and
its checks), its name to `TASK_NAMES`, and its tests.

The modules are imported when first asked for, so that loading a scenario does not build the
whole library. A task may import the layers below it, `base` to `identification`; `runs` and
what stands on it read the tasks through this registry.
"""

import dataclasses
import importlib
import typing

# The scenario's `task:` values, each a module under tasks/ that the registry loads by this name.
TASK_NAMES = ("press", "stiffness_probe", "tactile_avoidance", "minimum_impedance", "extended_impedance", "contact_isolation")


def _no_options(scenario) -> dict:
    return {}


@dataclasses.dataclass(frozen=True)
class Task:
    """One task.

    Attributes:
        name: the scenario's `task:` value, and the module's name.
        section: the scenario's key of the task's own section (`avoidance:`, say).
        spec_type: the section's dataclass (its fields with their units, its defaults).
        check_spec: (spec, scenario, num_joints) -> None, or ScenarioError naming the key: what
            the types alone do not check.
        build: (scenario, meshcat=None, **options) -> Station.
        summarize: (scenario, station, log, status, real_time_factor) -> dict with every key of
            `scoring.SUMMARY_KEYS`.
        plot: (log, summary, out_dir, station) -> the paths of the figures written.
        arms: the arms (`tactile_drake.arms`) it runs on.
        shipped_scenario: the file under examples/scenarios/ whose diagram `diagrams/` shows.
        prepare: (scenario) -> the options given to `build` before a run, also written into the
            summary (a calibration, say); none by default.
        monitors_faults: whether its diagram carries the sensor fault injection and the fault
            monitor (a scenario's `faults:` are allowed only there).
        model_file_arms: whether it also runs on an arm a scenario describes by its model file
            (`arm_model:`).
    """

    name: str
    section: str
    spec_type: type
    check_spec: typing.Callable
    build: typing.Callable
    summarize: typing.Callable
    plot: typing.Callable
    arms: tuple
    shipped_scenario: str
    prepare: typing.Callable = _no_options
    monitors_faults: bool = False
    model_file_arms: bool = False


def runs_on(found: Task, scenario) -> bool:
    """Whether the task `found` runs on the scenario's arm: one of its arms, or an arm the
    scenario describes by its model file where the task takes those."""
    return scenario.arm in found.arms or (found.model_file_arms and scenario.arm_model is not None)


def arms_phrase(found: Task) -> str:
    """The arms a task runs on, for an error."""
    return ", ".join(found.arms) + (" or an arm_model: of your own" if found.model_file_arms else "")


def task(name: str) -> Task:
    """The task `name`; ValueError naming the known tasks otherwise."""
    if name not in TASK_NAMES:
        raise ValueError(f"unknown task {name!r}; available: {', '.join(TASK_NAMES)}")
    found = importlib.import_module(f"{__name__}.{name}").TASK
    assert found.name == name, f"tasks/{name}.py defines the task {found.name!r}"
    return found


def all_tasks() -> list:
    """Every registered task, in `TASK_NAMES` order."""
    return [task(name) for name in TASK_NAMES]
