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


def test_ratios_only_runs_the_ratio_table_alone(tmp_path, monkeypatch, capsys):
    """`bench --ratios-only` measures the ratio table alone (`bench_tasks.ratios`, with the
    options given; never the whole bench), writes bench_ratios.json and prints the ratio table
    and the per-system table with a column per arm's case. The measures are stubbed: nothing is
    run or timed here."""
    import pytest

    from tactile_drake import cli
    from tactile_drake.bench import bench_tasks

    result = {
        "tasks": {"press": {"real_time_factor": 0.5, "stock_real_time_factor": 2.0, "ratio_vs_stock": 4.0, "simulated_s": 6.0}},
        "per_system_us": {
            "tactile_avoidance_wood": {"perception/gravity_observer": 120.0, "world/truth": 80.0},
            "minimum_impedance": {"hardware/incremental_encoders": 30.0},
            "extended_impedance": {"control/extended_impedance_controller": 90.0},
        },
        "machine": {"cores": 2, "cpu": "a CPU", "drake": "1.58.0", "python": "3.12.1"},
    }
    calls = []

    def ratios(repeats, materials, quick, progress=print):
        calls.append((repeats, materials, quick))
        return result

    monkeypatch.setattr(bench_tasks, "ratios", ratios)
    monkeypatch.setattr(bench_tasks, "benchmark", lambda *args, **kwargs: pytest.fail("the whole bench ran"))
    assert cli.main(["bench", "--ratios-only", "--repeats", "2", "--materials", "wood", "--out", str(tmp_path)]) == 0
    assert calls == [(2, ("wood",), False)]
    assert json.loads((tmp_path / "bench_ratios.json").read_text()) == result
    assert not (tmp_path / "bench.json").exists()
    printed = capsys.readouterr().out
    assert "ours / stock" in printed and "press" in printed
    header = next(line for line in printed.splitlines() if line.startswith("our systems, us per tick"))
    assert header.split()[-3:] == ["tactile_avoidance_wood", "minimum_impedance", "extended_impedance"]
    row = next(line for line in printed.splitlines() if line.startswith("hardware/incremental_encoders"))
    assert row.split()[1:] == ["-", "30", "-"]
    assert cli.main(["bench", "--ratios-only", "--quick", "--json", "--out", str(tmp_path)]) == 0
    assert calls[-1] == (3, bench_tasks.MATERIALS, True)
    assert json.loads(capsys.readouterr().out) == result
    with pytest.raises(SystemExit):
        cli.main(["bench", "observers", "--ratios-only"])
    assert "--ratios-only is an option of bench tasks" in capsys.readouterr().err


def test_bench_without_ratios_only_is_the_whole_bench(tmp_path, monkeypatch, capsys):
    from tactile_drake import cli
    from tactile_drake.bench import bench_tasks

    calls = []
    monkeypatch.setattr(bench_tasks, "benchmark", lambda *args, **kwargs: calls.append(args) or {"tasks": {}})
    monkeypatch.setattr(bench_tasks, "ratios", lambda *args, **kwargs: calls.append("ratios"))
    assert cli.main(["bench", "--json", "--repeats", "1", "--out", str(tmp_path)]) == 0
    assert calls == [(1, bench_tasks.MATERIALS, False)]
    assert json.loads((tmp_path / "bench.json").read_text()) == {"tasks": {}}
