"""`tactile-drake sweep`: expands a sweep file, validates every run's scenario before any runs,
runs those not done yet on a process pool or a Dask cluster, and records each as it finishes
(its summary or its error, then results.csv rebuilt), with a progress bar over the runs."""

import dataclasses
import os
import typing
from pathlib import Path

from tactile_drake.base.progress import run_count_bar
from tactile_drake.sweeps.sweep_executors import dask_outcomes, pool_outcomes
from tactile_drake.sweeps.sweep_folder import is_done, record_error, record_summary, write_manifest
from tactile_drake.sweeps.sweep_spec import check_runs, expand, load_sweep
from tactile_drake.sweeps.sweep_table import write_tables


@dataclasses.dataclass
class SweepResult:
    # Runs in the sweep.
    total: int
    # Done before this call (skipped).
    skipped: int
    # Run by this call, and of those the failed ones (error.json).
    ran: int
    failed: int
    # Stopped by Ctrl-C or SIGTERM before every run was done.
    interrupted: bool
    results_path: Path


def run_sweep(
    sweep_path,
    out_dir,
    workers: typing.Optional[int] = None,
    scheduler: typing.Optional[str] = None,
    progress: bool = True,
) -> SweepResult:
    """Runs the sweep file `sweep_path` into `out_dir`.

    Args:
        workers: processes of the local pool (default: the cores); ignored with `scheduler`.
        scheduler: a Dask scheduler's address (tcp://host:port) to run on instead of the pool.
        progress: show the bar over the runs.

    Raises ScenarioError (one line) for a bad sweep file or a bad run's scenario, before
    anything runs.
    """
    out = Path(out_dir)
    spec = load_sweep(sweep_path)
    runs = expand(spec)
    check_runs(runs)
    write_manifest(out, str(sweep_path), runs, spec.success)
    todo = [r for r in runs if not is_done(out, r.run_id)]
    results_path = write_tables(out)
    result = SweepResult(len(runs), len(runs) - len(todo), 0, 0, False, results_path)
    if not todo:
        return result
    jobs = [(r.run_id, r.scenario_yaml()) for r in todo]
    outcomes = dask_outcomes(jobs, scheduler) if scheduler else pool_outcomes(jobs, workers or os.cpu_count() or 1)
    bar = run_count_bar(len(runs), result.skipped) if progress else None
    try:
        for outcome in outcomes:
            if outcome.interrupted:
                continue
            if outcome.error is not None:
                record_error(out, outcome.run_id, outcome.error, outcome.traceback, outcome.wall_s, outcome.cpu_s)
                result.failed += 1
            else:
                record_summary(out, outcome.run_id, outcome.summary, outcome.wall_s, outcome.cpu_s)
            result.ran += 1
            write_tables(out)
            if bar is not None:
                if outcome.error is not None:
                    bar.set_postfix_str(f"{result.failed} failed", refresh=False)
                bar.update()
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        outcomes.close()
        if bar is not None:
            bar.close()
    write_tables(out)
    return result
