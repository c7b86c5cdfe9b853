"""`tactile-drake bench`, `bench sweep` and `bench arm-model` run and report every key (their figures are for the
README and the notes, never asserted: a benchmark is no timed test)."""

import json
import subprocess
import sys


def test_bench_reports_every_key(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "tactile_drake.cli", "bench", "--json", "--quick", "--repeats", "1", "--materials", "wood", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads(result.stdout)
    assert set(report) >= {"tasks", "per_system_us", "scaling", "machine"}
    assert set(report["tasks"]) == {"press", "stiffness_probe", "minimum_impedance", "extended_impedance", "tactile_avoidance_wood"}
    for row in report["tasks"].values():
        for key in ("real_time_factor", "stock_real_time_factor", "ratio_vs_stock", "real_time_factor_spread", "simulated_s"):
            assert key in row, key
        assert row["real_time_factor"] > 0 and row["stock_real_time_factor"] > 0
    assert "perception/contact_estimator" in report["per_system_us"]
    floor = report["python_floor"]
    assert set(floor) >= {"per_python_system_us_per_tick", "stock_us_per_tick", "python_systems_in_ours", "floor_ratio_vs_stock"}
    assert floor["python_systems_in_ours"] > 0 and floor["stock_us_per_tick"] > 0
    assert set(report["scaling"]) >= {"simulated_time", "simulated_time_linearity", "simulated_time_marginal_linearity", "pipeline_marginal_linearity", "objects", "resolution_hint_scale"}
    assert set(report["scaling"]["objects"]) == {"1", "5", "20"}
    load = report["scaling"]["load"]
    assert load["objects"] == 20 and load["status"] == "ok"
    assert set(load) >= {"simulated_s", "wall_s", "peak_rss_mb", "peak_rss_mb_at_a_tenth", "log_mb_beyond_a_tenth"}
    assert set(report["scaling"]["resolution_hint_scale"]) == {"0.5", "1.0", "2.0"}
    assert json.loads((tmp_path / "bench.json").read_text()) == report


def test_bench_sweep_reports_every_key(tmp_path):
    """The sweep bench in its quick mode: the same sweep on 1 and on 2 workers, its keys (the
    ratio is for the README, never asserted)."""
    result = subprocess.run(
        [sys.executable, "-m", "tactile_drake.cli", "bench", "sweep", "--json", "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads(result.stdout)
    assert set(report) == {"task", "runs", "duration_s", "wall_s", "ratio_2_over_1", "tables_identical", "cpu_share", "machine"}
    assert set(report["wall_s"]) == set(report["cpu_share"]) == {"1", "2"} and report["ratio_2_over_1"] > 0
    assert report["tables_identical"] is True
    assert json.loads((tmp_path / "bench_sweep.json").read_text()) == report


def test_bench_arm_model_reports_every_engine(tmp_path):
    """The arm model's bench in its quick mode: a time per tick for each engine and their
    results' difference (within rounding; the times are for the notes, never asserted)."""
    result = subprocess.run(
        [sys.executable, "-m", "tactile_drake.cli", "bench", "arm-model", "--json", "--quick"], capture_output=True, text=True, cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads(result.stdout)
    assert set(report) == {"arm", "calls", "repeats", "us_per_bundle_min", "us_per_bundle_median", "max_difference"}
    assert set(report["us_per_bundle_min"]) == set(report["us_per_bundle_median"]) == {"pinocchio", "drake"}
    assert min(report["us_per_bundle_min"].values()) > 0 and report["max_difference"] < 1e-12


def test_marginal_cost_is_the_slope_between_durations():
    from tactile_drake.bench.bench_tasks import marginal_cost_s_per_s

    # A run costing 2 s to start and 0.5 s a simulated second: 4.5, 9.5, 17, 32 s at 5, 15, 30, 60 s.
    assert marginal_cost_s_per_s([5, 15, 30, 60], [4.5, 9.5, 17.0, 32.0]) == [0.5, 0.5, 0.5]
    assert marginal_cost_s_per_s([5, 15], [4.5, 14.5]) == [1.0]
