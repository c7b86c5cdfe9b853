"""`tactile-drake sweep-report DIR`: what a sweep's results.csv says, in figures and report.md.

It plots what the table has, for a sweep of any task: the stiffness estimate against the truth
with its error band, the histogram of the sweep's main error (`main_error`: of the stiffness
estimate, the contour, the contact point, the final position and the tracking, the first a
success criterion names, else the first there is), the success rate by
material (where the sweep names success criteria), and writes report.md: the runs by status, the
error's statistics, the success rate by material, by any other swept name and by the true class,
the failures' causes, and for a contact_isolation sweep its contacts by link (`isolation_report`).
"""

import collections
import math
import typing
from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.sweeps.isolation_report import isolation_lines
from tactile_drake.sweeps.sweep_folder import MANIFEST, read_manifest
from tactile_drake.sweeps.sweep_table import RESULTS, cell_value, flatten, read_table

ESTIMATE, TRUTH = "summary.stiffness_estimate_n_per_m", "summary.stiffness_true_n_per_m"
OUTCOME = "summary.avoidance_outcome"
# The error a histogram shows: the first of these columns the table has, with its unit's scale.
ERRORS = (
    ("derived.stiffness_relative_error", "stiffness estimate's relative error", "%", 100.0),
    ("summary.contour_error_max_m", "contour's largest error", "mm", 1000.0),
    ("summary.contact_point_error_m", "contact point's error", "mm", 1000.0),
    ("summary.final_position_error_m", "final position error", "mm", 1000.0),
    ("summary.rms_tracking_error_m", "RMS tracking error", "mm", 1000.0),
)


def error_statistics(values) -> dict:
    """count, mean, standard deviation, median of the size, 95th percentile of the size, largest size."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if not len(v):
        return {"count": 0}
    size = np.abs(v)
    return {
        "count": int(len(v)),
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
        "median_abs": float(np.median(size)),
        "p95_abs": float(np.percentile(size, 95)),
        "max_abs": float(size.max()),
    }


def stiffness_band_label(stiffness_n_per_m: float) -> str:
    """The half-decade a stiffness falls in: 1000-3162 N/m for 2000 N/m."""
    k = math.floor(2 * math.log10(stiffness_n_per_m))
    lo, hi = 10 ** (k / 2), 10 ** ((k + 1) / 2)
    return f"{lo:.0f}-{hi:.0f} N/m"


def _label_order(label: str) -> tuple:
    """Labels that start with a number (stiffness bands) by that number, then the others by name."""
    head = label.split("-")[0].split(" ")[0]
    try:
        return (0, float(head), label)
    except ValueError:
        return (1, 0.0, label)


def rate_by_group(labels, successes) -> typing.Dict[str, tuple]:
    """label -> (successes, runs); stiffness bands in increasing order, names in sorted order."""
    counts = collections.defaultdict(lambda: [0, 0])
    for label, success in zip(labels, successes):
        counts[label][0] += int(bool(success))
        counts[label][1] += 1
    return {label: tuple(counts[label]) for label in sorted(counts, key=_label_order)}


def material_labels(rows: list) -> typing.Tuple[str, list]:
    """(what the groups are, one label per row): the swept material's name, else the half-decade
    of its swept stiffness, else the true class."""
    columns = rows[0].keys() if rows else ()
    names = [c for c in columns if c.endswith(".material")]
    stiffness = [c for c in columns if c.endswith(".material.stiffness_n_per_m")]
    labels = []
    for row in rows:
        name = next((row[c] for c in names if row[c]), None)
        k = next((cell_value(row[c]) for c in stiffness if row[c]), None)
        labels.append(name or (stiffness_band_label(k) if k else None) or row.get("summary.classification_true") or "unknown")
    what = "material" if names else "nominal stiffness (swept)" if stiffness else "true class"
    return what, labels


def other_groupings(rows: list, swept: typing.Iterable[str]) -> typing.Dict[str, list]:
    """column -> one label per row, for the swept text columns of 2-8 values (a shape, say) and
    the true class: the success rate by each is in report.md beside the one by material."""
    groupings = {}
    for column in [c for c in swept if not c.endswith(".material")] + ["summary.classification_true"]:
        labels = [row.get(column) or "none" for row in rows]
        if 2 <= len(set(labels)) <= 8 and all(isinstance(cell_value(x), str) for x in labels):
            groupings[column] = labels
    return groupings


def _numbers(rows: list, column: str) -> list:
    return [cell_value(r.get(column, "")) for r in rows]


def _plot_estimate_against_truth(rows: list, out: Path):
    pairs = [(t, e) for t, e in zip(_numbers(rows, TRUTH), _numbers(rows, ESTIMATE)) if isinstance(t, float) and isinstance(e, float) and math.isfinite(e)]
    if len(pairs) < 2:
        return None
    plt = pyplot()
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    truth, estimate = np.array(pairs).T
    relative = (estimate - truth) / truth
    mean, std = relative.mean(), relative.std(ddof=1)
    line = np.geomspace(truth.min() * 0.8, truth.max() * 1.25, 50)
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.fill_between(line, line * (1 + mean - 2 * std), line * (1 + mean + 2 * std), color="C0", alpha=0.2, label=f"mean {100 * mean:+.1f} % \u00b1 2 s.d. ({200 * std:.1f} %)")
    ax.plot(line, line, "k--", lw=1, label="estimate = truth")
    ax.plot(truth, estimate, "C0o", ms=4, label=f"{len(truth)} runs")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = [m * 10**e for e in range(1, 8) for m in (1, 2, 5) if line[0] <= m * 10**e <= line[-1]]
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_ticks(ticks)
        axis.set_minor_formatter(NullFormatter())
        axis.set_major_formatter(ScalarFormatter())
    ax.set_xlabel("true stiffness at the contact [N/m]")
    ax.set_ylabel("estimated stiffness [N/m]")
    ax.legend(loc="upper left")
    ax.grid(True, which="both", alpha=0.3)
    path = save_figure(fig, out / "estimate_vs_truth.png", dpi=100)
    return path


def present_errors(rows: list) -> list:
    """(column, name, unit, values in that unit) of each of ERRORS the rows have."""
    found = []
    for column, name, unit, scale in ERRORS:
        values = [v * scale for v in _numbers(rows, column) if isinstance(v, float)]
        if values:
            found.append((column, name, unit, values))
    return found


def main_error(errors: list, criteria: list):
    """The error the histogram shows: the first whose figure a success criterion names (its key
    starts with the column's name), else the first there is; None without any."""
    for error in errors:
        if any(c.key.startswith(error[0].split(".")[-1]) for c in criteria):
            return error
    return errors[0] if errors else None


def _plot_error_histogram(error, out: Path):
    if error is None:
        return None
    plt = pyplot()

    _, name, unit, values = error
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.hist(values, bins=min(20, max(5, len(values) // 3)), color="C1", edgecolor="k")
    ax.set_xlabel(f"{name} [{unit}]")
    ax.set_ylabel("runs")
    path = save_figure(fig, out / "error_histogram.png", dpi=100)
    return path


def _plot_success_by_material(rates: dict, what: str, out: Path):
    if not rates:
        return None
    plt = pyplot()

    labels = list(rates)
    fractions = [100 * s / n for s, n in rates.values()]
    fig, ax = plt.subplots(figsize=(max(4.5, 1.3 * len(labels)), 4))
    bars = ax.bar(labels, fractions, color="C2", edgecolor="k")
    for bar, (s, n) in zip(bars, rates.values()):
        ax.annotate(f"{s}/{n}", (bar.get_x() + bar.get_width() / 2, bar.get_height()), ha="center", va="bottom")
    ax.set_ylim(0, 110)
    ax.set_xlabel(what)
    ax.set_ylabel("success rate [%]")
    ax.tick_params(axis="x", rotation=20)
    path = save_figure(fig, out / "success_by_material.png", dpi=100)
    return path


def failure_causes(rows: list) -> typing.Dict[str, int]:
    """Cause -> runs, over the runs that ran: each failed criterion's figure, and a status other
    than ok."""
    causes = collections.Counter()
    for row in rows:
        if row["status"] not in ("ok", "pending", "error"):
            causes[f"status {row['status']}"] += 1
        for phrase in filter(None, (row.get("failed") or "").split("; ")):
            causes[phrase.split(" ")[0]] += 1
    return dict(causes.most_common())


def error_causes(rows: list) -> typing.Dict[str, int]:
    """The errors of the runs that failed to run, by what they name first (a key, an exception)."""
    return dict(collections.Counter(r["error"].split(":")[0] for r in rows if r["status"] == "error").most_common())


def _rate_table(what: str, rates: dict) -> list:
    return ["", f"| {what} | successes | runs | rate |", "|---|---|---|---|"] + [f"| {label} | {s} | {n} | {100 * s / n:.0f} % |" for label, (s, n) in rates.items()]


def _markdown(rows, manifest, errors, rates, what, other_rates, figures) -> str:
    status = collections.Counter(r["status"] for r in rows)
    lines = [f"# Sweep report: {manifest.source}", "", f"{len(rows)} runs: " + ", ".join(f"{n} {s}" for s, n in sorted(status.items())) + "."]
    outcomes = collections.Counter(r.get(OUTCOME) or "" for r in rows if r["status"] not in ("pending", "error"))
    if any(outcomes):
        # How each run that ran ended (a task that says so: the avoidance's outcome).
        lines += ["", f"By outcome (`{OUTCOME}`): " + ", ".join(f"{n} {o or 'none'}" for o, n in sorted(outcomes.items())) + "."]
    if errors:
        lines += ["", "## Errors", "", "| figure | runs | mean | s.d. | median of size | 95th percentile of size | largest size |", "|---|---|---|---|---|---|---|"]
        for column, name, unit, values in errors:
            stats = error_statistics(values)
            lines.append(f"| {name} [{unit}] (`{column}`) | {stats['count']} | {stats['mean']:+.2f} | {stats['std']:.2f} | {stats['median_abs']:.2f} | {stats['p95_abs']:.2f} | {stats['max_abs']:.2f} |")
    if rates:
        done = sum(n for _, n in rates.values())
        won = sum(s for s, _ in rates.values())
        criteria = ", ".join(f"{c.key} {c.test.replace('_', ' ')} {c.value}" for c in manifest.success)
        lines += ["", f"## Success ({criteria})", "", f"{won} of the {done} runs that ran ({100 * won / done:.0f} %)."]
        lines += _rate_table(what, rates)
        for column, column_rates in other_rates.items():
            lines += _rate_table(f"`{column}`", column_rates)
        causes = failure_causes(rows)
        if causes:
            lines += ["", "Failures' causes (a run may have several):", ""] + [f"- {cause}: {n}" for cause, n in causes.items()]
            failed = [r for r in rows if r.get("success") == "false"]
            lines += ["", "| run | why |", "|---|---|"] + [f"| {r['id']} | {r['failed']} |" for r in failed[:30]]
    lines += isolation_lines(rows)  # a contact_isolation sweep's contacts by link
    errors = error_causes(rows)
    if errors:
        lines += ["", f"## Runs that failed to run ({sum(errors.values())}, in error.json)", ""] + [f"- {cause}: {n}" for cause, n in errors.items()]
        lines += ["", "| run | error |", "|---|---|"] + [f"| {r['id']} | {r['error']} |" for r in rows if r["status"] == "error"][:30]
    if figures:
        lines += ["", "## Figures", ""] + [f"![{p.stem}]({p.name})" for p in figures]
    return "\n".join(lines) + "\n"


def write_report(sweep_dir) -> list:
    """The figures the table allows and report.md, into `sweep_dir`; their paths."""
    import matplotlib

    matplotlib.use("Agg")
    out = Path(sweep_dir)
    if not (out / RESULTS).is_file() or not (out / MANIFEST).is_file():
        raise ScenarioError(f"{out}: not a sweep's folder (no {RESULTS} and {MANIFEST}); run tactile-drake sweep SWEEP.yaml --out {out} first")
    rows = read_table(out / RESULTS)
    manifest = read_manifest(out)
    finished = [r for r in rows if r["status"] != "pending"]
    errors = present_errors(finished)
    scored = [r for r in finished if r.get("success")]  # the runs that ran, where criteria are named
    successes = [r["success"] == "true" for r in scored]
    what, labels = material_labels(scored)
    rates = rate_by_group(labels, successes) if scored else {}
    swept = sorted({column[1:] for run in manifest.runs for column in flatten(run.overrides, "")})
    other_rates = {column: rate_by_group(column_labels, successes) for column, column_labels in other_groupings(scored, swept).items()}
    figures = [p for p in (
        _plot_estimate_against_truth(finished, out),
        _plot_error_histogram(main_error(errors, manifest.success), out),
        _plot_success_by_material(rates, what, out),
    ) if p is not None]
    report = out / "report.md"
    report.write_text(_markdown(rows, manifest, errors, rates, what, other_rates, figures))
    return figures + [report]
