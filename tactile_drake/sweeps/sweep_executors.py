"""Where a sweep's runs execute: a local process pool (the default) or a Dask cluster. Both take
the runs as (id, scenario text) and yield each `RunOutcome` as it finishes; both call the same
`sweep_worker.execute_run`.

Stopping (Ctrl-C, SIGTERM, or the caller leaving the loop): the runs not started are cancelled.
On the pool the runs under way end at their simulation's next step (the workers get SIGINT) and
are dropped; on a Dask cluster they cannot be interrupted and run to their end on the workers,
their results unused.
"""

import contextlib
import multiprocessing
import os
import signal
import typing
from concurrent.futures import ProcessPoolExecutor, as_completed

from tactile_drake.core.scenario import ScenarioError
from tactile_drake.sweeps.sweep_worker import SINGLE_THREAD_ENVIRONMENT, RunOutcome, execute_run, start_pool_worker

Job = typing.Tuple[str, str]  # (run id, scenario YAML)


def _outcome(future, run_id: str) -> RunOutcome:
    """The future's outcome; a worker that failed outside the run (killed, or without the
    package) is that run's error, so the sweep goes on."""
    try:
        return future.result()
    except Exception as e:
        line = (str(e).splitlines() or [""])[0]
        return RunOutcome(run_id, None, f"the worker failed: {type(e).__name__}: {line}", None, 0.0, 0.0)


@contextlib.contextmanager
def environment(variables: dict):
    """`os.environ` with `variables` set, restored after (child processes started inside inherit them)."""
    saved = {name: os.environ.get(name) for name in variables}
    os.environ.update(variables)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def pool_outcomes(jobs: typing.List[Job], workers: int) -> typing.Iterator[RunOutcome]:
    """The jobs on a ProcessPoolExecutor of `workers` spawned processes, one thread each."""
    context = multiprocessing.get_context("spawn")  # no fork of a process that holds Drake's threads
    executor = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=start_pool_worker)
    futures, finished = [], False
    try:
        with environment(SINGLE_THREAD_ENVIRONMENT):  # the workers start at the first submits
            futures = [executor.submit(execute_run, *job) for job in jobs]
        run_ids = {future: run_id for future, (run_id, _) in zip(futures, jobs)}
        for future in as_completed(futures):
            yield _outcome(future, run_ids[future])
        finished = True
    finally:
        if not finished:
            for future in futures:
                future.cancel()
            for child in multiprocessing.active_children():
                with contextlib.suppress(ProcessLookupError):
                    os.kill(child.pid, signal.SIGINT)
        executor.shutdown(wait=True, cancel_futures=True)


def dask_outcomes(jobs: typing.List[Job], address: str) -> typing.Iterator[RunOutcome]:
    """The jobs on the Dask cluster whose scheduler is at `address` (tcp://host:port)."""
    from distributed import Client
    from distributed import as_completed as dask_as_completed

    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as e:
        raise ScenarioError(f"--scheduler {address}: cannot reach the Dask scheduler ({(str(e).splitlines() or [''])[0]})") from None
    futures = []
    try:
        futures = [client.submit(execute_run, *job, pure=False) for job in jobs]
        run_ids = {future.key: run_id for future, (run_id, _) in zip(futures, jobs)}
        for future in dask_as_completed(futures):
            yield _outcome(future, run_ids[future.key])
    finally:
        client.cancel(futures)
        client.close()
