"""One run of a sweep, as a pure function of its id and scenario text: the same call on a
process-pool worker and on a Dask worker (which may be another machine, with no shared folder).

`execute_run` runs the scenario in a temporary folder and returns its summary (or its one-line
error) to the sweep's process, which writes the run's files. Each worker computes on one thread:
the pool's workers inherit `SINGLE_THREAD_ENVIRONMENT` from the sweep's process, Dask's nanny
sets the same variables for its workers by default (distributed.nanny.pre-spawn-environ).
"""

import dataclasses
import os
import signal
import tempfile
import time
import traceback
import typing

from tactile_drake.sweeps.run_record import RunRecord, is_finished

# BLAS and OpenMP thread pools of one: N workers on N cores, not N x cores threads.
SINGLE_THREAD_ENVIRONMENT = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
}


@dataclasses.dataclass(frozen=True)
class RunOutcome(RunRecord):
    """A worker's result for one run (`RunRecord`), with the failed run's traceback and the
    worker's times."""

    # The failed run's traceback.
    traceback: typing.Optional[str]
    # The worker's wall time for the run, and the CPU time its process spent on it (all its
    # threads: above the wall time, the run used more than one core), seconds.
    wall_s: float
    cpu_s: float = 0.0

    @property
    def interrupted(self) -> bool:
        """Stopped by a signal: neither finished nor failed (a rerun runs it)."""
        return self.error is None and not is_finished(self.summary)


def start_pool_worker() -> None:
    """A pool worker's initializer: SIGINT (Ctrl-C in the terminal) and SIGTERM end the run under
    way at the simulation's next step, as `tactile-drake run` does; the sweep then drops it."""
    from tactile_drake.core.simulation import STOP_REQUEST

    signal.signal(signal.SIGINT, STOP_REQUEST)
    signal.signal(signal.SIGTERM, STOP_REQUEST)


def execute_run(run_id: str, scenario_yaml: str) -> RunOutcome:
    """Runs one scenario (no progress bar, no plots) and returns its outcome; never raises for
    the run's own failure."""
    for name, value in SINGLE_THREAD_ENVIRONMENT.items():
        os.environ.setdefault(name, value)
    from tactile_drake.core.scenario import ScenarioError
    from tactile_drake.tasks.scenario_file import load_scenario_text
    from tactile_drake.core.simulation import STOP_REQUEST
    from tactile_drake.runs.runner import run

    start, start_cpu = time.perf_counter(), time.process_time()

    def outcome(summary=None, error=None, trace=None) -> RunOutcome:
        return RunOutcome(run_id, summary, error, trace, time.perf_counter() - start, time.process_time() - start_cpu)

    try:
        if STOP_REQUEST.is_set():  # queued before the stop: not started
            return outcome()
        scenario = load_scenario_text(scenario_yaml, f"run {run_id}")
        with tempfile.TemporaryDirectory(prefix=f"tactile-drake-{run_id}-") as folder:
            return outcome(summary=run(scenario, folder, progress=False, plots=False).summary)
    except KeyboardInterrupt:
        return outcome()
    except ScenarioError as e:
        return outcome(error=str(e))
    except Exception as e:  # the run's failure is its result: recorded, and the sweep goes on
        line = (str(e).splitlines() or [""])[0]
        return outcome(error=f"{type(e).__name__}: {line}", trace=traceback.format_exc())
