"""The contact_isolation sweep's table by link (`sweeps.isolation_report`), on rows written by hand
as results.csv has them (text cells), each figure against a hand-worked number."""

import pytest

from tactile_drake.sweeps.isolation_report import CANDIDATE_RADIUS_M, force_relative_error, isolation_lines, link_group_figures, push_records


def _push(link_true, detected=True, named=None, ambiguous=False, point_error=0.004, nearest=0.003, force_est=(3.0, 4.0, 0.0), force_true=(0.0, 5.0, 0.0)):
    named = link_true if named is None else named
    cells = {
        "contact_true": "true", "detected": "true" if detected else "false", "link_index_true": str(link_true), "link_index_named": str(named),
        "point_estimated": "true", "point_ambiguous": "true" if ambiguous else "false", "point_error_m": str(point_error),
        "point_candidate_nearest_truth_m": str(nearest), "force_reached_detection_force": "true",
    }
    cells.update({f"force_estimated_W_n.{i}": str(v) for i, v in enumerate(force_est)})
    cells.update({f"force_true_W_n.{i}": str(v) for i, v in enumerate(force_true)})
    return cells


def _row(run_id, pushes, model_error=0.0, status="ok"):
    row = {"id": run_id, "status": status, "isolation.model_mass_error.0": str(model_error), "isolation.model_com_error.0": str(-model_error)}
    for k, cells in enumerate(pushes):
        row.update({f"summary.pushes.{k}.{name}": value for name, value in cells.items()})
    return row


def test_pushes_are_gathered_from_every_run_that_ran_with_its_model_error():
    rows = [_row("0000", [_push(5), _push(6)], 0.05), _row("0001", [_push(2)]), {"id": "0002", "status": "error", "error": "refused"}]
    records = push_records(rows)
    assert [(r["id"], r["link_index_true"], r["model_error"]) for r in records] == [("0000", "5", 0.05), ("0000", "6", 0.05), ("0001", "2", 0.0)]


def test_the_force_error_is_of_the_magnitudes():
    # |(3, 4, 0)| = 5 against |(0, 5, 0)| = 5: the direction's error does not count
    assert force_relative_error(_push(5)) == pytest.approx(0.0)
    assert force_relative_error(_push(5, force_est=(0.0, 0.0, 5.5))) == pytest.approx(0.1)
    assert force_relative_error({"force_true_W_n.0": "1"}) is None


def test_a_group_counts_detections_links_points_and_candidate_sets():
    records = [
        _push(5, point_error=0.002), _push(5, point_error=0.006, force_est=(0.0, 0.0, 4.0)), _push(5, detected=False, named=4, point_error=0.010),
        _push(2, ambiguous=True, nearest=0.004), dict(_push(2, ambiguous=True, nearest=CANDIDATE_RADIUS_M + 0.001), force_reached_detection_force="false"),
    ]
    f = link_group_figures(records)
    assert (f["contacts"], f["detected"], f["link_right"], f["fixed"], f["ambiguous"], f["truth_in_candidates"]) == (5, 4, 4, 3, 2, 1)
    assert (f["strong"], f["strong_detected"], f["strong_link_right"]) == (4, 3, 3)
    assert f["point_error_median_m"] == pytest.approx(0.006)
    assert f["point_error_p95_m"] == pytest.approx(0.006 + 0.9 * 0.004)  # numpy's linear interpolation between 6 and 10 mm
    assert f["force_error_median"] == pytest.approx(0.0)  # of 0, 0.2 and 0
    assert f["pressed"] == 0 and f["stiffness_error_median"] is None
    pressed = [dict(_push(6), pressed="true", stiffness_relative_error=e) for e in ("0.03", "-0.08", "0.2")]
    g = link_group_figures(pressed + [dict(_push(6), pressed="false")])
    assert (g["pressed"], g["stiffness_within_10_percent"]) == (3, 2) and g["stiffness_error_median"] == pytest.approx(0.08)


def test_the_report_tables_each_model_error_by_the_true_link():
    pressed = dict(_push(5), pressed="true", stiffness_relative_error="-0.12")
    lines = isolation_lines([_row("0000", [pressed], 0.05), _row("0001", [_push(2, ambiguous=True)], 0.0)])
    text = "\n".join(lines)
    assert "Model error 0 % (1 pushes)" in text and "Model error 5 % (1 pushes)" in text
    assert "| link 3 | 1 | 1 (100 %) | 1 (100 %) | 1 (100 %) | 1 (100 %) | 0 |  |  |  | 1 | 1 (100 %) | 0 |  |  |" in text
    assert "| link 6 | 1 | 1 (100 %) | 1 (100 %) | 1 (100 %) | 1 (100 %) | 1 | 4.0 | 4.0 | 0 % | 0 |  | 1 | 12.0 % | 0 (0 %) |" in text
    assert isolation_lines([{"id": "0000", "status": "ok", "summary.max_contact_force_n": "3.0"}]) == []
