"""Sweeps: the sweep file's expansion against hand-written runs; bad files end in one
line and exit 2; the same small sweep gives the same table bytes on a process pool and on a Dask
LocalCluster; a failed run is recorded and the sweep goes on; an interrupted sweep's rerun runs
only the missing runs; the report draws what the table has."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from tactile_drake.cli import main
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.sweeps.sweep_folder import is_done, record_error, record_summary, write_manifest
from tactile_drake.sweeps.sweep_report import error_statistics, main_error, present_errors, rate_by_group, stiffness_band_label
from tactile_drake.sweeps.sweep_spec import Criterion, check_runs, expand, load_sweep, load_sweep_text, set_path, success_failures
from tactile_drake.sweeps.sweep_table import flatten, format_cell, read_table, write_tables

from conftest import ROOT

PRESS = ROOT / "examples" / "scenarios" / "press_sponge.yaml"
SWEEPS = ROOT / "examples" / "sweeps"
BASE = {"arm": "tsetserukou", "task": "press", "duration_s": 1.0, "objects": [{"name": "block", "shape": "box", "size_m": [0.1, 0.1, 0.1], "material": "sponge"}]}


def _sweep(**sections) -> str:
    return yaml.safe_dump({"base": BASE, **sections}, sort_keys=False)


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "tactile_drake.cli", *args], capture_output=True, text=True, cwd=cwd)


def test_set_path_goes_through_mappings_and_list_items():
    data = {"objects": [{"size_m": [0.1, 0.2, 0.3], "material": "wood"}]}
    assert set_path(data, "objects.0.size_m.2", 0.5)["objects"][0]["size_m"] == [0.1, 0.2, 0.5]
    assert set_path(data, "probe.safety_torque_nm", 2.0)["probe"] == {"safety_torque_nm": 2.0}
    assert data["objects"][0]["size_m"][2] == 0.3  # a copy: the base is untouched
    with pytest.raises(ValueError, match="objects.1: no item 1 in a list of 1"):
        set_path(data, "objects.1.material", "wood")
    with pytest.raises(ValueError, match="objects.0.material: is 'wood', not a mapping"):
        set_path(data, "objects.0.material.stiffness_n_per_m", 300.0)


def test_grid_is_the_cartesian_product_last_field_fastest():
    runs = expand(load_sweep_text(_sweep(set={"duration_s": 0.5}, grid={"seed": [0, 1], "objects.0.material": ["sponge", "wood"]})))
    assert [r.overrides for r in runs] == [
        {"seed": 0, "objects.0.material": "sponge"},
        {"seed": 0, "objects.0.material": "wood"},
        {"seed": 1, "objects.0.material": "sponge"},
        {"seed": 1, "objects.0.material": "wood"},
    ]
    assert [(r.scenario["seed"], r.scenario["objects"][0]["material"], r.scenario["duration_s"]) for r in runs] == [
        (0, "sponge", 0.5), (0, "wood", 0.5), (1, "sponge", 0.5), (1, "wood", 0.5),
    ]
    assert [r.run_id[:5] for r in runs] == ["0000-", "0001-", "0002-", "0003-"]
    assert all(len(r.run_id) == 13 and int(r.run_id[5:], 16) >= 0 for r in runs)
    # Stable: the same file gives the same ids; another base gives other ones.
    again = expand(load_sweep_text(_sweep(set={"duration_s": 0.5}, grid={"seed": [0, 1], "objects.0.material": ["sponge", "wood"]})))
    assert [r.run_id for r in again] == [r.run_id for r in runs]
    longer = expand(load_sweep_text(_sweep(set={"duration_s": 0.6}, grid={"seed": [0, 1], "objects.0.material": ["sponge", "wood"]})))
    assert not {r.run_id for r in longer} & {r.run_id for r in runs}


def test_draws_times_grid_times_points_and_a_later_section_sets_part_of_a_list():
    points = [{"objects.0.size_m": [0.1, 0.1, 0.1]}, {"objects.0.size_m": [0.2, 0.1, 0.1]}]
    random = {"count": 2, "seed": 0, "fields": {"objects.0.size_m.2": {"uniform": [0.05, 0.06]}}}
    runs = expand(load_sweep_text(_sweep(grid={"seed": [3, 4]}, points=points, random=random)))
    z0, z1 = (0.05 + (0.06 - 0.05) * float(u) for u in np.random.default_rng(0).random(2))
    assert [(r.scenario["seed"], r.scenario["objects"][0]["size_m"]) for r in runs] == [
        (3, [0.1, 0.1, z0]), (3, [0.2, 0.1, z0]), (4, [0.1, 0.1, z0]), (4, [0.2, 0.1, z0]),
        (3, [0.1, 0.1, z1]), (3, [0.2, 0.1, z1]), (4, [0.1, 0.1, z1]), (4, [0.2, 0.1, z1]),
    ]
    # The swept fields as the run has them: the point's list with the drawn item in it.
    assert runs[1].overrides == {"seed": 3, "objects.0.size_m": [0.2, 0.1, z0], "objects.0.size_m.2": z0}


def test_random_draws_are_seeded_field_after_field():
    fields = {
        "objects.0.material": {"choice": ["sponge", "wood", "rubber"]},
        "press.force_setpoint_n": {"log_uniform": [1.0, 9.0]},
        "seed": {"integers": [5, 7]},
        "objects.0.position_m": {"segment": [[0.0, 0.0, -0.4], [0.2, 0.0, -0.5]]},
    }
    runs = expand(load_sweep_text(_sweep(random={"count": 5, "seed": 11, "fields": fields})))
    rng = np.random.default_rng(11)
    for r in runs:
        material = ["sponge", "wood", "rubber"][int(rng.integers(3))]
        force = 1.0 * 9.0 ** rng.random()
        seed = int(rng.integers(5, 8))
        t = rng.random()
        assert r.overrides["objects.0.material"] == material
        assert r.overrides["press.force_setpoint_n"] == pytest.approx(force, rel=1e-12)
        assert r.overrides["seed"] == seed and 5 <= seed <= 7
        np.testing.assert_allclose(r.overrides["objects.0.position_m"], [0.2 * t, 0.0, -0.4 - 0.1 * t], atol=1e-12)
    again = expand(load_sweep_text(_sweep(random={"count": 5, "seed": 11, "fields": fields})))
    assert [r.overrides for r in again] == [r.overrides for r in runs]
    other = expand(load_sweep_text(_sweep(random={"count": 5, "seed": 12, "fields": fields})))
    assert [r.overrides for r in other] != [r.overrides for r in runs]


@pytest.mark.parametrize("text, message", [
    ("base: {arm: tsetserukou}\ngrid: {seed: 3}\n", "grid.seed: expected a non-empty list"),
    ("base: {arm: tsetserukou}\n", "nothing to vary"),
    ("grid: {seed: [1]}\n", "base: missing"),
    ("base: nowhere.yaml\ngrid: {seed: [1]}\n", "base: cannot read the scenario"),
    ("base: {arm: tsetserukou}\ngrids: {seed: [1]}\n", "grids: unknown key"),
    ("base: {arm: tsetserukou}\nrandom: {count: 3, seed: 0, fields: {seed: {gaussian: [0, 1]}}}\n", "random.fields.seed: unknown draw 'gaussian'"),
    ("base: {arm: tsetserukou}\nrandom: {count: 3, seed: 0, fields: {duration_s: {log_uniform: [0, 1]}}}\n", "log-uniform range must be positive"),
    ("base: {arm: tsetserukou}\ngrid: {seed: [1]}\npoints: [{seed: 2}]\n", "seed: varied by both grid and points"),
    ("base: {arm: tsetserukou}\ngrid: {duration_s: [1.0, -2.0]}\n", "run 0001-"),
    ("base: {arm: tsetserukou}\ngrid: {objects.0.material: [wood]}\n", "grid.objects.0.material: objects: missing, so it has no item 0"),
    ("base: [unclosed\n", "not valid YAML"),
])
def test_a_bad_sweep_file_ends_in_one_line_and_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(")):
        check_runs(expand(load_sweep(path)))
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert not (tmp_path / "out").exists()  # nothing ran, nothing written


def test_a_bad_run_is_named_with_its_fields():
    with pytest.raises(ScenarioError, match=r'run 0001-[0-9a-f]{8} \{"duration_s": -2.0\}: duration_s: must be positive'):
        check_runs(expand(load_sweep_text(_sweep(grid={"duration_s": [1.0, -2.0]}))))


@pytest.mark.parametrize("name, at_least, task", [("stiffness_accuracy", 50, "stiffness_probe"), ("avoidance_robustness", 40, "tactile_avoidance"), ("avoidance_table_top", 20, "tactile_avoidance"), ("avoidance_upper_arm", 20, "tactile_avoidance"), ("panda_isolation", 100, "contact_isolation")])
def test_the_example_sweeps_validate(name, at_least, task):
    runs = expand(load_sweep(SWEEPS / f"{name}.yaml"))
    scenarios = check_runs(runs)
    assert len(runs) >= at_least and len(scenarios) == len(runs)
    assert {s.task for s in scenarios.values()} == {task}
    assert len({r.run_id for r in runs}) == len(runs)


def test_a_report_of_a_folder_that_is_no_sweep_ends_in_one_line(tmp_path, capsys):
    assert main(["sweep-report", str(tmp_path)]) == 2
    assert "not a sweep's folder" in capsys.readouterr().err


def test_flatten_and_cells():
    summary = {"a": 1.5, "b": None, "c": [1, 2, 3], "d": list(range(10)), "e": [[1, 2]], "f": {"g": True}, "p": [{"x": 1}, {"x": 2, "y": None}], "m": [{"x": 1}, 2]}
    assert flatten(summary, "summary") == {"summary.a": 1.5, "summary.c.0": 1, "summary.c.1": 2, "summary.c.2": 3, "summary.f.g": True, "summary.p.0.x": 1, "summary.p.1.x": 2}
    assert [format_cell(v) for v in (None, True, 3, 0.1, float("nan"), "wood")] == ["", "true", "3", "0.1", "nan", "wood"]


def test_the_table_is_built_from_the_runs_folders(tmp_path):
    """A done run, a failed one and a pending one, recorded by hand: the table's bytes."""
    spec = load_sweep_text(_sweep(grid={"seed": [0, 1, 2]}, success={"max_contact_force_n": {"below": 10.0}}))
    runs = expand(spec)
    write_manifest(tmp_path, "sweep.yaml", runs, spec.success)
    summary = {
        "status": "ok", "real_time_factor": 0.31, "max_contact_force_n": 2.5, "contact_link": "forearm",
        "stiffness_estimate_n_per_m": 1100.0, "stiffness_true_n_per_m": 1000.0, "classification": "safe",
        "classification_true": "safe", "contour_estimated_m": [[0.1, 0.0, -0.3]] * 10, "first_contact_time_s": None,
    }
    record_summary(tmp_path, runs[0].run_id, summary, wall_s=12.0, cpu_s=11.5)
    record_error(tmp_path, runs[1].run_id, "RuntimeError: boom", "Traceback ...", wall_s=1.0, cpu_s=0.9)
    write_tables(tmp_path)
    a, b, c = (r.run_id for r in runs)
    assert (tmp_path / "results.csv").read_text() == (
        "id,status,error,success,failed,seed,summary.classification,summary.classification_true,summary.contact_link,"
        "summary.max_contact_force_n,summary.status,summary.stiffness_estimate_n_per_m,summary.stiffness_true_n_per_m,"
        "derived.classification_correct,derived.stiffness_relative_error,derived.stiffness_relative_error_abs\n"
        f"{a},ok,,true,,0,safe,safe,forearm,2.5,ok,1100.0,1000.0,true,0.1,0.1\n"
        f"{b},error,RuntimeError: boom,,,1,,,,,,,,,,\n"
        f"{c},pending,,,,2,,,,,,,,,,\n"
    )
    assert (tmp_path / "timing.csv").read_text() == f"id,wall_s,cpu_s,summary.real_time_factor\n{a},12.0,11.5,0.31\n{b},1.0,0.9,\n"
    assert is_done(tmp_path, a) and not is_done(tmp_path, b) and not is_done(tmp_path, c)


def test_success_criteria_name_what_failed():
    criteria = [Criterion("target_reached", "equals", True), Criterion("max_contact_force_n", "below", 10.0), Criterion("contour_error_max_m", "at_most", 0.005)]
    assert success_failures({"target_reached": True, "max_contact_force_n": 4.0, "contour_error_max_m": 0.005}, criteria) == []
    assert success_failures({"target_reached": False, "max_contact_force_n": 12.5, "contour_error_max_m": None}, criteria) == [
        "target_reached False is not equals True", "max_contact_force_n 12.5 is not below 10.0", "contour_error_max_m missing",
    ]


def test_report_statistics():
    stats = error_statistics([0.1, -0.2, 0.3, None])
    assert stats["count"] == 3 and stats["mean"] == pytest.approx(0.2 / 3) and stats["max_abs"] == pytest.approx(0.3)
    assert stats["median_abs"] == pytest.approx(0.2) and stats["std"] == pytest.approx(np.std([0.1, -0.2, 0.3], ddof=1))
    assert [stiffness_band_label(k) for k in (300.0, 2000.0, 9000.0)] == ["100-316 N/m", "1000-3162 N/m", "3162-10000 N/m"]
    assert rate_by_group(["wood", "sponge", "wood"], [True, True, False]) == {"sponge": (1, 1), "wood": (1, 2)}
    assert list(rate_by_group(["1000-3162 N/m", "316-1000 N/m"], [True, False])) == ["316-1000 N/m", "1000-3162 N/m"]
    rows = [{"derived.stiffness_relative_error": "0.05", "summary.contour_error_max_m": "0.002"}, {"derived.stiffness_relative_error": "", "summary.contour_error_max_m": "0.004"}]
    errors = present_errors(rows)
    assert [(column, values) for column, _, _, values in errors] == [("derived.stiffness_relative_error", [5.0]), ("summary.contour_error_max_m", [2.0, 4.0])]
    assert main_error(errors, [Criterion("contour_error_max_m", "at_most", 0.005)])[0] == "summary.contour_error_max_m"
    assert main_error(errors, [])[0] == "derived.stiffness_relative_error" and main_error([], []) is None


def _small_sweep(tmp_path, runs_ok: int = 2, overlapping: bool = True, later_duration_s: float | None = None):
    """Presses of 0.4 s simulated, one per noise seed (those after the first `later_duration_s`
    long, where given), and (`overlapping`) one whose block starts inside the forearm: an error
    at the run's start."""
    points = [{"seed": s} if s == 0 or later_duration_s is None else {"seed": s, "duration_s": later_duration_s} for s in range(runs_ok)]
    if overlapping:
        points.append({"seed": 0, "objects.0.position_m": [0.12, 0.0, -0.30]})
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump({"base": str(PRESS), "set": {"duration_s": 0.4}, "points": points}))
    return path


def test_pool_and_dask_give_the_same_table_and_a_failed_run_is_recorded(tmp_path):
    from distributed import LocalCluster

    sweep = _small_sweep(tmp_path)
    pool = _cli("sweep", str(sweep), "--out", str(tmp_path / "pool"), "--workers", "2", "--no-progress")
    assert pool.returncode == 0, pool.stderr[-2000:]
    assert "3 runs: 0 already done, 3 run on the process pool (1 failed)" in pool.stdout
    rows = read_table(tmp_path / "pool" / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "ok", "error"]
    assert "objects[0].position_m" in rows[2]["error"] and "overlaps the arm's forearm" in rows[2]["error"]
    error = json.loads((tmp_path / "pool" / "runs" / rows[2]["id"] / "error.json").read_text())
    assert error["error"] == rows[2]["error"]
    assert "summary.real_time_factor" not in rows[0] and float(rows[0]["summary.end_time_s"]) == pytest.approx(0.4)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        dask = _cli("sweep", str(sweep), "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address, "--no-progress")
    assert dask.returncode == 0, dask.stderr[-2000:]
    assert f"3 run on the Dask cluster at {cluster.scheduler_address} (1 failed)" in dask.stdout
    assert (tmp_path / "dask" / "results.csv").read_bytes() == (tmp_path / "pool" / "results.csv").read_bytes()


def test_an_interrupted_sweep_reruns_only_the_missing_runs(tmp_path, capsys):
    # The runs after the first are 2 s simulated (several seconds each on one worker), so that the
    # interrupt lands while one is under way. The sweep starts with SIGINT ignored, as a job that a
    # script starts with `&` (or nohup) does: Python then installs no Ctrl-C handler of its own,
    # and the sweep must (it ran on to its end under .ci/run started so).
    sweep = _small_sweep(tmp_path, runs_ok=4, overlapping=False, later_duration_s=2.0)
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "tactile_drake.cli", "sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    deadline = time.monotonic() + 120
    while not list(out.glob("runs/*/summary.json")) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.1)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr[-2000:]
    assert "interrupted: rerun the same command to finish" in stdout
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")}
    assert 1 <= len(done) < 4
    rows = read_table(out / "results.csv")
    assert sorted(r["status"] for r in rows) == sorted(["ok"] * len(done) + ["pending"] * (4 - len(done)))

    rerun = _cli("sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-progress")
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    assert f"4 runs: {len(done)} already done, {4 - len(done)} run on the process pool" in rerun.stdout
    after = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")}
    assert len(after) == 4 and all(after[run_id] == mtime for run_id, mtime in done.items())
    assert [r["status"] for r in read_table(out / "results.csv")] == ["ok"] * 4
    assert main(["sweep", str(sweep), "--out", str(out), "--no-progress"]) == 0
    assert "4 runs: 4 already done, 0 run" in capsys.readouterr().out

    assert main(["sweep-report", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "4 runs: 4 ok." in text and "contact point" not in text  # a press has no error to histogram
