"""A sweep's output folder: its manifest and one folder per run, each run's state read back.

```
DIR/sweep.json               the sweep: its file, every run's id and swept fields, the success criteria
DIR/results.csv              one row per run (sweep_table), rebuilt after each run
DIR/timing.csv               each finished run's wall and CPU time, its real-time factor (not in results.csv)
DIR/runs/<id>/spec.json      the run's id, index and swept fields
DIR/runs/<id>/scenario.yaml  its whole scenario (`tactile-drake run` it for the log and the plots)
DIR/runs/<id>/summary.json   its summary, once it has run to the end (any status but interrupted)
DIR/runs/<id>/error.json     or the one-line error (and the traceback) of a run that failed
DIR/runs/<id>/timing.json    the worker's wall and CPU time for it, seconds
```

Every file is written atomically (files.write_atomically): a killed sweep leaves whole files.
A run is done when its summary.json holds a status other than interrupted; a rerun runs the
others (a failed run again too).
"""

import dataclasses
import json
import typing
from pathlib import Path

from tactile_drake.base.files import write_atomically
from tactile_drake.sweeps.run_record import RunRecord, is_finished
from tactile_drake.sweeps.sweep_spec import Criterion, RunSpec

MANIFEST = "sweep.json"


@dataclasses.dataclass(frozen=True)
class ManifestRun:
    run_id: str
    # Field path -> value, the run's swept fields.
    overrides: dict


@dataclasses.dataclass(frozen=True)
class Manifest:
    # The sweep file it was expanded from.
    source: str
    runs: typing.List[ManifestRun]
    success: typing.List[Criterion]


@dataclasses.dataclass(frozen=True)
class RunState(RunRecord):
    """What a run's folder says of it (`RunRecord`): its status and the worker's times."""

    # pending (not run, or interrupted), error, or the summary's status (ok, diverged, ...).
    status: str
    # The worker's wall and CPU time for the run, seconds (None before it ran).
    wall_s: typing.Optional[float]
    cpu_s: typing.Optional[float] = None


def _write_json(path: Path, data) -> None:
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    write_atomically(path, lambda f: f.write(text.encode()))


def _read_json(path: Path):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None


def run_dir(out: Path, run_id: str) -> Path:
    return Path(out) / "runs" / run_id


def write_manifest(out: Path, source: str, runs: typing.List[RunSpec], success: typing.List[Criterion]) -> None:
    """The manifest, and each run's spec.json and scenario.yaml (the runs' folders made)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / MANIFEST, {
        "source": str(source),
        "runs": [{"id": r.run_id, "overrides": r.overrides} for r in runs],
        "success": [dataclasses.asdict(c) for c in success],
    })
    for r in runs:
        folder = run_dir(out, r.run_id)
        folder.mkdir(parents=True, exist_ok=True)
        _write_json(folder / "spec.json", {"id": r.run_id, "index": r.index, "overrides": r.overrides})
        text = r.scenario_yaml()
        write_atomically(folder / "scenario.yaml", lambda f: f.write(text.encode()))


def read_manifest(out: Path) -> Manifest:
    """The manifest of the sweep in `out`; FileNotFoundError when there is none."""
    path = Path(out) / MANIFEST
    data = json.loads(path.read_text())
    runs = [ManifestRun(r["id"], r["overrides"]) for r in data["runs"]]
    return Manifest(data["source"], runs, [Criterion(**c) for c in data["success"]])


def record_summary(out: Path, run_id: str, summary: dict, wall_s: float, cpu_s: float) -> None:
    """A run's summary (its old error, if any, removed) and its times."""
    folder = run_dir(out, run_id)
    _write_json(folder / "timing.json", {"wall_s": wall_s, "cpu_s": cpu_s})
    _write_json(folder / "summary.json", summary)
    (folder / "error.json").unlink(missing_ok=True)


def record_error(out: Path, run_id: str, error: str, traceback: typing.Optional[str], wall_s: float, cpu_s: float) -> None:
    """A failed run's one-line error and traceback, and its times."""
    folder = run_dir(out, run_id)
    _write_json(folder / "timing.json", {"wall_s": wall_s, "cpu_s": cpu_s})
    _write_json(folder / "error.json", {"error": error, "traceback": traceback})


def run_state(out: Path, run_id: str) -> RunState:
    """What the run's folder says about it."""
    folder = run_dir(out, run_id)
    timing = _read_json(folder / "timing.json") or {}
    wall_s, cpu_s = timing.get("wall_s"), timing.get("cpu_s")
    summary = _read_json(folder / "summary.json")
    if is_finished(summary):
        return RunState(run_id, summary, None, status=str(summary.get("status")), wall_s=wall_s, cpu_s=cpu_s)
    error = _read_json(folder / "error.json")
    if error is not None:
        return RunState(run_id, None, error["error"], status="error", wall_s=wall_s, cpu_s=cpu_s)
    return RunState(run_id, None, None, status="pending", wall_s=None)


def is_done(out: Path, run_id: str) -> bool:
    """Whether the run has its summary (a rerun skips it)."""
    return run_state(out, run_id).summary is not None
