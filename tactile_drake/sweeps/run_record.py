"""What a sweep knows of one run, wherever it reads it: the run's id, its summary or its one-line
error (`RunRecord`), and when a summary means the run has finished (`is_finished`). A worker's
result (`sweep_worker.RunOutcome`) and what a run's folder says (`sweep_folder.RunState`) are
both records."""

import dataclasses
import typing


def is_finished(summary: typing.Optional[dict]) -> bool:
    """Whether `summary` is that of a run that ran to its end: any status but interrupted (a
    rerun runs the others)."""
    return summary is not None and summary.get("status") != "interrupted"


@dataclasses.dataclass(frozen=True)
class RunRecord:
    run_id: str
    # The run's summary.json content; None when it failed, was interrupted or has not run.
    summary: typing.Optional[dict]
    # The one-line error of a failed run.
    error: typing.Optional[str]
