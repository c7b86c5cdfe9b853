"""The table of a sweep's runs, DIR/results.csv: one row per run, sorted by id.

Columns: `id`, `status` (pending | error | the summary's status), `error` (a failed run's one-line
error), `success` and `failed` (when the sweep names success criteria: true/false and the
criteria a run failed; empty for a run that failed to run, whose `error` says why), the swept fields under their paths (`objects.0.material.stiffness_n_per_m`),
then the summary's scalar figures as `summary.<key>`, nested ones flattened with dots
(`summary.contact_centre_of_pressure_m.0`), a short list of mappings by index
(`summary.pushes.0.point_error_m`); lists of more than `MAX_FLATTENED_ITEMS` items, and lists of
lists, are left out (they stay in each run's summary.json). Last the figures derived
from the summary (`derived_figures`) as `derived.<name>`; success criteria may name them too.

Timing is not in results.csv: the real-time factor and the wall time differ from one machine
and one run to the next, so they go to DIR/timing.csv (with each run's CPU time). results.csv is a function of the runs'
scenarios alone: the same sweep gives the same bytes on a process pool and on a Dask cluster.
"""

import csv
import io
import math
import typing
from pathlib import Path

from tactile_drake.base.files import write_atomically
from tactile_drake.sweeps.sweep_folder import read_manifest, run_state
from tactile_drake.sweeps.sweep_spec import success_failures

RESULTS = "results.csv"
TIMING = "timing.csv"
# Summary keys that measure the machine, not the run.
TIMING_KEYS = ("real_time_factor",)
# Long enough for a value per joint of a 7-joint arm (the swept model error of each link).
MAX_FLATTENED_ITEMS = 8


def flatten(value, prefix: str) -> typing.Dict[str, typing.Any]:
    """Scalars of `value` by dotted name under `prefix`: a mapping's items by key, a short list of
    scalars or of mappings by index; None, long lists and lists of lists give nothing."""
    if isinstance(value, dict):
        flat = {}
        for key, item in value.items():
            flat.update(flatten(item, f"{prefix}.{key}"))
        return flat
    if isinstance(value, (list, tuple)):
        if len(value) > MAX_FLATTENED_ITEMS or any(isinstance(v, (list, tuple)) for v in value):
            return {}
        if value and all(isinstance(v, dict) for v in value):
            flat = {}
            for i, item in enumerate(value):
                flat.update(flatten(item, f"{prefix}.{i}"))
            return flat
        if any(isinstance(v, dict) for v in value):
            return {}
        return {f"{prefix}.{i}": v for i, v in enumerate(value) if v is not None}
    return {} if value is None else {prefix: value}


def derived_figures(summary: typing.Optional[dict]) -> dict:
    """Figures a sweep compares that a summary holds only in parts: the stiffness estimate's
    relative error (signed, and its size) and whether the class is right, where the run has them."""
    summary = summary or {}
    derived = {}
    estimate, true = summary.get("stiffness_estimate_n_per_m"), summary.get("stiffness_true_n_per_m")
    if isinstance(estimate, (int, float)) and isinstance(true, (int, float)) and true > 0 and math.isfinite(estimate):
        derived["stiffness_relative_error"] = (estimate - true) / true
        derived["stiffness_relative_error_abs"] = abs(estimate - true) / true
    if summary.get("classification") is not None and summary.get("classification_true") is not None:
        derived["classification_correct"] = summary["classification"] == summary["classification_true"]
    return derived


def format_cell(value) -> str:
    """A cell's text: true/false, integers as such, floats by repr (the shortest exact), nan as nan."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def table_rows(out: Path) -> typing.Tuple[list, list]:
    """(columns, rows as dicts) of the sweep in `out`, from its manifest and its runs' folders."""
    manifest = read_manifest(out)
    swept_columns, summary_columns, derived_columns, rows = {}, set(), set(), []
    criteria = manifest.success
    for run in sorted(manifest.runs, key=lambda r: r.run_id):
        state = run_state(out, run.run_id)
        row = {"id": run.run_id, "status": state.status, "error": state.error}
        derived = derived_figures(state.summary)
        if criteria and state.status not in ("pending", "error"):
            failed = success_failures({**state.summary, **derived}, criteria)
            row.update(success=not failed, failed="; ".join(failed))
        for path, value in run.overrides.items():
            for column, cell in flatten(value, path).items():
                swept_columns.setdefault(column, None)
                row[column] = cell
        summary = {k: v for k, v in (state.summary or {}).items() if k not in TIMING_KEYS}
        for key, value in summary.items():
            for column, cell in flatten(value, f"summary.{key}").items():
                summary_columns.add(column)
                row[column] = cell
        for key, value in derived.items():
            derived_columns.add(f"derived.{key}")
            row[f"derived.{key}"] = value
        rows.append(row)
    fixed = ["id", "status", "error"] + (["success", "failed"] if criteria else [])
    return fixed + list(swept_columns) + sorted(summary_columns) + sorted(derived_columns), rows


def _csv_bytes(columns: list, rows: list) -> bytes:
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([format_cell(row.get(c)) for c in columns])
    return text.getvalue().encode()


def write_tables(out: Path) -> Path:
    """Rebuilds DIR/results.csv and DIR/timing.csv from the runs' folders (atomically); returns
    the results' path."""
    out = Path(out)
    columns, rows = table_rows(out)
    results = _csv_bytes(columns, rows)
    write_atomically(out / RESULTS, lambda f: f.write(results))
    timing_rows = []
    for row in rows:
        state = run_state(out, row["id"])
        if state.wall_s is not None:
            rtf = (state.summary or {}).get("real_time_factor")
            timing_rows.append({"id": row["id"], "wall_s": state.wall_s, "cpu_s": state.cpu_s, "summary.real_time_factor": rtf})
    timing = _csv_bytes(["id", "wall_s", "cpu_s", "summary.real_time_factor"], timing_rows)
    write_atomically(out / TIMING, lambda f: f.write(timing))
    return out / RESULTS


def read_table(path: Path) -> typing.List[dict]:
    """results.csv as dicts of text (use `cell_value` for numbers and booleans)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def cell_value(text: str):
    """A cell back as None, bool, float or the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text
