"""The task registry: one module per task under `tactile_drake/tasks/`, each defining `TASK`.

A `Task` says how to build the task's diagram from a scenario, how to score a run of it, how to
plot it, and which arms it runs on. `runs.runner.run` looks the scenario's task up here and has
no per-task branch. Adding a task means adding one module here, its name to `TASK_NAMES` and
its section in the scenario (both in `core/scenario.py`), and its tests.

The modules are imported when first asked for, so that loading a scenario does not build the
whole library. A task may import the layers below it, `base` to `identification`; `runs` and
what stands on it read the tasks through this registry.
"""

import dataclasses
import importlib
import typing

from tactile_drake.core.scenario import TASK_NAMES


def _no_options(scenario) -> dict:
    return {}


@dataclasses.dataclass(frozen=True)
class Task:
    """One task.

    Attributes:
        name: the scenario's `task:` value, and the module's name.
        build: (scenario, meshcat=None, **options) -> Station.
        summarize: (scenario, station, log, status, real_time_factor) -> dict with every key of
            `scoring.SUMMARY_KEYS`.
        plot: (log, summary, out_dir, station) -> the paths of the figures written.
        arms: the arms (`tactile_drake.arms`) it runs on.
        shipped_scenario: the file under examples/scenarios/ whose diagram `diagrams/` shows.
        prepare: (scenario) -> the options given to `build` before a run, also written into the
            summary (a calibration, say); none by default.
    """

    name: str
    build: typing.Callable
    summarize: typing.Callable
    plot: typing.Callable
    arms: tuple
    shipped_scenario: str
    prepare: typing.Callable = _no_options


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
