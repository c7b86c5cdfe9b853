"""The contact_isolation sweep's own table in report.md: its pushes (`summary.pushes.K.*` of every
run's row) grouped by the link the truth says was touched, with what each group's contacts
measured: how many the observer detected, how many it named the right link for, the contact
point's and the force's errors where it fixed a point, where it returned a candidate set
instead (a link with too few joints before it) how often the truth lay within the set, and where
the arm pressed back (a run with `press_back_m`) the stiffness's error against the plant's.

Plain functions of results.csv's rows (`sweep_table.read_table`); `sweep_report` calls
`isolation_lines` for a sweep whose rows have pushes."""

import math
import re
import typing

import numpy as np

# A candidate set holds the truth when one of its points lies within this of the truth's centre of
# pressure, m: the isolator's surface spacing (`contact_isolation_scores.SURFACE_SPACING_M`), so
# that the truth is one of the set's surface points to the grid's resolution.
CANDIDATE_RADIUS_M = 0.01

_PUSH_COLUMN = re.compile(r"^summary\.pushes\.(\d+)\.(.+)$")


def push_records(rows: list) -> typing.List[dict]:
    """Every push of every run that ran, as a mapping of its figures (`summary.pushes.K.<name>` ->
    name), with the run's `id` and its model error (`model_error`: the largest size of the swept
    `isolation.model_mass_error.*` and `isolation.model_com_error.*`, 0 where not swept)."""
    records = []
    for row in rows:
        if row.get("status") in ("pending", "error"):
            continue
        pushes: typing.Dict[int, dict] = {}
        for column, value in row.items():
            match = _PUSH_COLUMN.match(column)
            if match and value is not None and value != "":
                pushes.setdefault(int(match.group(1)), {})[match.group(2)] = value
        errors = [abs(float(v)) for c, v in row.items() if c.startswith(("isolation.model_mass_error.", "isolation.model_com_error.")) and v not in (None, "")]
        for k in sorted(pushes):
            records.append(dict(pushes[k], id=row.get("id"), model_error=max(errors, default=0.0)))
    return records


def _truthy(value) -> bool:
    return value is True or str(value).lower() == "true"


def _number(value) -> typing.Optional[float]:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def force_relative_error(record: dict) -> typing.Optional[float]:
    """|F_estimated| / |F_true| - 1 at the sample the point was scored at; None without both."""
    estimated = [_number(record.get(f"force_estimated_W_n.{i}")) for i in range(3)]
    true = [_number(record.get(f"force_true_W_n.{i}")) for i in range(3)]
    if None in estimated or None in true or not np.linalg.norm(true) > 0:
        return None
    return float(np.linalg.norm(estimated) / np.linalg.norm(true) - 1.0)


def _link_right(record: dict) -> bool:
    return _number(record.get("link_index_named")) == _number(record.get("link_index_true"))


def link_group_figures(records: list) -> dict:
    """One group's figures: contacts (those the truth has), detected, link named right, and over
    the contacts whose point was fixed (not ambiguous) the point error's median and 95th
    percentile (m) and the force's relative error's median size; over the ambiguous ones, the
    share whose candidate set holds the truth (within CANDIDATE_RADIUS_M)."""
    touched = [r for r in records if _truthy(r.get("contact_true"))]
    strong = [r for r in touched if _truthy(r.get("force_reached_detection_force"))]
    fixed = [r for r in touched if _truthy(r.get("point_estimated")) and not _truthy(r.get("point_ambiguous"))]
    ambiguous = [r for r in touched if _truthy(r.get("point_estimated")) and _truthy(r.get("point_ambiguous"))]
    point_errors = [e for e in (_number(r.get("point_error_m")) for r in fixed) if e is not None]
    force_errors = [abs(e) for e in (force_relative_error(r) for r in fixed) if e is not None]
    nearest = [_number(r.get("point_candidate_nearest_truth_m")) for r in ambiguous]
    measured = [r for r in touched if _truthy(r.get("pressed")) and _number(r.get("stiffness_relative_error")) is not None]
    stiffness_errors = [abs(_number(r["stiffness_relative_error"])) for r in measured]
    return {
        "contacts": len(touched),
        "detected": sum(_truthy(r.get("detected")) for r in touched),
        "strong": len(strong),
        "strong_detected": sum(_truthy(r.get("detected")) for r in strong),
        "strong_link_right": sum(_link_right(r) for r in strong),
        "link_right": sum(_link_right(r) for r in touched),
        "fixed": len(fixed),
        "point_error_median_m": float(np.median(point_errors)) if point_errors else None,
        "point_error_p95_m": float(np.percentile(point_errors, 95)) if point_errors else None,
        "force_error_median": float(np.median(force_errors)) if force_errors else None,
        "ambiguous": len(ambiguous),
        "truth_in_candidates": sum(n is not None and n <= CANDIDATE_RADIUS_M for n in nearest),
        "pressed": len(measured),
        "stiffness_error_median": float(np.median(stiffness_errors)) if stiffness_errors else None,
        "stiffness_within_10_percent": sum(e <= 0.10 for e in stiffness_errors),
    }


def _link_label(record: dict) -> str:
    index = _number(record.get("link_index_true"))
    return f"link {int(index) + 1}" if index is not None else "none"


def _mm(value) -> str:
    return "" if value is None else f"{1000 * value:.1f}"


def _share(count: int, total: int) -> str:
    return "" if not total else f"{count} ({100 * count / total:.0f} %)"


def isolation_lines(rows: list) -> typing.List[str]:
    """report.md's section of a contact_isolation sweep: a table by the touched link (the truth's,
    numbered base to tip) for each model error swept; [] where the rows have no pushes."""
    records = push_records(rows)
    if not records:
        return []
    lines = ["", "## Contacts by link", "", f"A candidate set holds the truth where one of its points lies within {1000 * CANDIDATE_RADIUS_M:.0f} mm of the true centre of pressure."]
    for error in sorted({r["model_error"] for r in records}):
        group = [r for r in records if r["model_error"] == error]
        lines += ["", f"Model error {100 * error:.0f} % ({len(group)} pushes):", ""]
        lines += ["| link (truth) | contacts | detected | of 3 N or more: detected | link named right | of 3 N or more: link right | point fixed | point error median [mm] | 95th percentile [mm] | force error median | ambiguous | truth in the set | pressed | stiffness error median | within 10 % |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        labels = sorted({_link_label(r) for r in group}, key=lambda s: (s == "none", s))
        for label in labels + ["all"]:
            f = link_group_figures([r for r in group if label == "all" or _link_label(r) == label])
            force = "" if f["force_error_median"] is None else f"{100 * f['force_error_median']:.0f} %"
            stiffness = "" if f["stiffness_error_median"] is None else f"{100 * f['stiffness_error_median']:.1f} %"
            lines.append(
                f"| {label} | {f['contacts']} | {_share(f['detected'], f['contacts'])} | {_share(f['strong_detected'], f['strong'])} | {_share(f['link_right'], f['contacts'])} | {_share(f['strong_link_right'], f['strong'])} | {f['fixed']} | "
                f"{_mm(f['point_error_median_m'])} | {_mm(f['point_error_p95_m'])} | {force} | {f['ambiguous']} | {_share(f['truth_in_candidates'], f['ambiguous'])} | "
                f"{f['pressed']} | {stiffness} | {_share(f['stiffness_within_10_percent'], f['pressed'])} |"
            )
    return lines
