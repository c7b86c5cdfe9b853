"""Runs a scenario: its task builds the diagram, the simulation runs with a progress bar, the task
scores and plots it, and the summary, log and plots are written. No task is special here: what
differs between tasks is in their module under `tasks/`."""

import dataclasses
import json
from pathlib import Path

import numpy as np

from tactile_drake.base.files import plot_atomically, write_atomically
from tactile_drake.core.scenario import Scenario, ScenarioError
from tactile_drake.core.scoring import json_ready
from tactile_drake.core.simulation import collect_log, simulate
from tactile_drake.core.start_check import check_start_clear, check_target_clear
from tactile_drake.core.station import Station
from tactile_drake.tasks import arms_phrase, runs_on
from tactile_drake.tasks import task as find_task


@dataclasses.dataclass
class RunResult:
    summary: dict
    log: dict  # signal name -> array, with "time_s"
    station: Station


def run(scenario: Scenario, out_dir, meshcat=None, html_path=None, progress=True, plots=True) -> RunResult:
    """Runs `scenario` and writes `summary.json`, `log.npz` and plots into `out_dir`.

    Args:
        meshcat: a Meshcat to draw to live (and record), or None.
        html_path: where to save the recording as standalone HTML (needs `meshcat`).
        progress: show a progress bar.
        plots: write the task's figures.
    """
    task = find_task(scenario.task)
    if not runs_on(task, scenario):
        raise ScenarioError(f"arm: the task {task.name} runs on {arms_phrase(task)}, not {scenario.arm}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    options = task.prepare(scenario)
    station = task.build(scenario, meshcat, **options)
    check_start_clear(station)
    check_target_clear(station)
    status, wall_s, context = simulate(station, scenario.duration_s, scenario.seed, progress, simulator_config=scenario.simulator_config)
    log = collect_log(station, context)
    end_s = float(context.get_time())
    summary = task.summarize(scenario, station, log, status, end_s / wall_s)
    # duration_s is the bound; a run ends earlier, a settle time after its task is over.
    summary.update(options, end_time_s=end_s)
    summary = json_ready(summary)
    write_atomically(out_dir / "summary.json", lambda f: f.write((json.dumps(summary, indent=2, allow_nan=False) + "\n").encode()))
    write_atomically(out_dir / "log.npz", lambda f: np.savez_compressed(f, **log))
    if plots:
        plot_atomically(task, log, summary, out_dir, station)
    if html_path is not None and meshcat is not None:
        from tactile_drake.core.visualization import save_static_html

        save_static_html(meshcat, html_path)
    return RunResult(summary, log, station)


def read_run(out_dir):
    """A run that `run` wrote whole into `out_dir` before, read back (its summary and log; no
    station), or None where either file is missing."""
    out_dir = Path(out_dir)
    summary, log = out_dir / "summary.json", out_dir / "log.npz"
    if not (summary.is_file() and log.is_file()):
        return None
    with np.load(log) as arrays:
        return RunResult(json.loads(summary.read_text()), dict(arrays), None)
