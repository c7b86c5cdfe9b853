"""The `tactile-drake` command: run | sweep | sweep-report | calibrate | diagrams | bench."""

import argparse
import contextlib
import json
import os
import signal
import sys
import tempfile
from pathlib import Path

from tactile_drake.core.scenario import ScenarioError


def _matplotlib_cache_exists() -> bool:
    """Whether matplotlib's font cache is already in its default place ($XDG_CACHE_HOME or
    ~/.cache, then matplotlib/): then matplotlib only reads it."""
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "matplotlib"
    return any(cache.glob("fontlist-v*.json"))


@contextlib.contextmanager
def _matplotlib_cache_kept_out_of_home():
    """matplotlib writes its font cache (and makes its config folder) under $HOME on first use;
    a run writes nothing outside --out and the HTML path, so unless MPLCONFIGDIR is set or the
    cache is already there, it is a temporary folder removed at the end (the cache is then
    rebuilt each run, about 2 s of CPU)."""
    if "MPLCONFIGDIR" in os.environ or _matplotlib_cache_exists():
        yield
        return
    with tempfile.TemporaryDirectory(prefix="tactile-drake-matplotlib-") as folder:
        os.environ["MPLCONFIGDIR"] = folder
        try:
            yield
        finally:
            del os.environ["MPLCONFIGDIR"]


def _cmd_run(args) -> int:
    with _matplotlib_cache_kept_out_of_home():
        return _run(args)


def _run(args) -> int:
    from tactile_drake.tasks.scenario_file import load_scenario
    from tactile_drake.core.simulation import STOP_REQUEST
    from tactile_drake.runs.runner import run

    scenario = load_scenario(args.scenario)
    # SIGINT (Ctrl-C) and SIGTERM end a run at the simulation's next step: the summary (status
    # interrupted) and the log up to that moment are written.
    signal.signal(signal.SIGINT, STOP_REQUEST)
    signal.signal(signal.SIGTERM, STOP_REQUEST)
    meshcat = None
    if args.meshcat or args.html:
        from pydrake.geometry import Meshcat, MeshcatParams

        meshcat = Meshcat(MeshcatParams(host="localhost"))
        if args.meshcat:
            print(f"Meshcat is live at {meshcat.web_url()}")
    try:
        result = run(
            scenario,
            args.out,
            meshcat=meshcat,
            html_path=args.html,
            progress=not args.no_progress,
        )
    except KeyboardInterrupt as e:  # stopped in a task's preparation, before the run's own simulation
        print(f"tactile-drake: interrupted before the run began ({e or 'signal'}); nothing written", file=sys.stderr)
        return 130
    print(f"wrote {Path(args.out) / 'summary.json'} (status {result.summary['status']})")
    if args.html:
        print(f"wrote {args.html}")
    return 0 if result.summary["status"] == "ok" else 1


def _interrupt(signum, frame):
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _cmd_sweep(args) -> int:
    from tactile_drake.sweeps.sweep_runner import run_sweep

    if args.workers is not None and args.workers < 1:
        raise ScenarioError(f"--workers: expected at least 1, got {args.workers}")
    # SIGINT (Ctrl-C) and SIGTERM stop a sweep: the runs not started are cancelled, those under
    # way on the pool end at their next step; what finished stays recorded. SIGINT's handler is
    # set here too: Python leaves SIGINT ignored where it started ignored (a job started with `&`
    # by a script, or under nohup), and the sweep would then run on to its end.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        result = run_sweep(args.sweep, args.out, args.workers, args.scheduler, progress=not args.no_progress)
    except KeyboardInterrupt as e:  # while the sweep was being expanded and checked
        print(f"tactile-drake: interrupted before any run began ({e or 'signal'})", file=sys.stderr)
        return 130
    where = f"the Dask cluster at {args.scheduler}" if args.scheduler else "the process pool"
    print(
        f"{result.total} runs: {result.skipped} already done, {result.ran} run on {where}"
        f"{f' ({result.failed} failed)' if result.failed else ''}"
        f"{', interrupted: rerun the same command to finish' if result.interrupted else ''}"
    )
    print(f"wrote {result.results_path}")
    return 130 if result.interrupted else 0


def _cmd_sweep_report(args) -> int:
    from tactile_drake.sweeps.sweep_report import write_report

    for path in write_report(args.dir):
        print(f"wrote {path}")
    return 0


def calibration_table() -> dict:
    """name -> (probe-measured stiffness, Table II value or None), for every library material."""
    from tactile_drake.world.contact_probe import reference_block_stiffness_n_per_m
    from tactile_drake.world.materials import LIBRARY, TABLE_II_STIFFNESS_N_PER_M, calibrated_pressure_gradient

    table = {}
    for name, material in LIBRARY.items():
        gradient = calibrated_pressure_gradient(material.stiffness_n_per_m)
        table[name] = (
            reference_block_stiffness_n_per_m(gradient),
            TABLE_II_STIFFNESS_N_PER_M.get(name),
            gradient,
        )
    return table


def _cmd_calibrate(args) -> int:
    table = calibration_table()
    if args.json:
        print(json.dumps({name: round(k, 3) for name, (k, _, _) in table.items()}))
        return 0
    print("Probe: forearm (r = 0.030 m) across the 0.10 m face of a 0.20 x 0.10 x 0.20 m block,")
    print("secant stiffness between 1 N and 3 N of normal force.\n")
    print(f"{'material':<14} {'probe k [N/m]':>14} {'Table II k_o':>13} {'error':>7} {'G [Pa/m]':>11}")
    for name, (k, paper, gradient) in table.items():
        paper_text = f"{paper:13.2f}" if paper else f"{'-':>13}"
        error = f"{100 * (k - paper) / paper:+6.2f}%" if paper else f"{'-':>7}"
        print(f"{name:<14} {k:14.2f} {paper_text} {error} {gradient:11.4g}")
    print(f"\naluminium / wood = {table['aluminium'][0] / table['wood'][0]:.0f}")
    return 0


def _cmd_diagrams(args) -> int:
    from tactile_drake.runs.diagrams import write_diagrams

    for path in write_diagrams(args.out):
        print(f"wrote {path}")
    return 0


def _cmd_bench(args) -> int:
    if args.which == "observers":
        return _bench_observers(args)
    if args.which == "sweep":
        return _bench_sweep(args)
    if args.which == "arm-model":
        return _bench_arm_model(args)
    from tactile_drake.bench import bench_tasks

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    quiet = (lambda message: print(message, file=sys.stderr)) if args.json else print
    measure, file_name = (bench_tasks.ratios, "bench_ratios.json") if args.ratios_only else (bench_tasks.benchmark, "bench.json")
    result = measure(args.repeats, tuple(args.materials or bench_tasks.MATERIALS), args.quick, progress=quiet)
    (out / file_name).write_text(json.dumps(result, indent=2) + "\n")
    if args.json:
        print(json.dumps(result))
        return 0
    _print_ratio_table(result, args.repeats)
    if args.ratios_only:
        _print_per_system_table(result["per_system_us"])
        print(f"wrote {out / file_name}")
        return 0
    floor = result["python_floor"]
    print(
        f"\nthe Python floor: an idle Python system adds {floor['per_python_system_us_per_tick']:.1f} us a tick to the stand-in's "
        f"{floor['stock_us_per_tick']:.0f}; our {floor['python_systems_in_ours']} make the least ratio to stock {floor['floor_ratio_vs_stock']:.2f}"
    )
    print("our systems on the main demo, per tick (under cProfile): " + ", ".join(f"{m} {us:.0f} us" for m, us in result["per_system_us"].items()))
    scaling = result["scaling"]
    print(
        f"wall time per further simulated second, largest over smallest from {min(scaling['simulated_time'], key=float)} to "
        f"{max(scaling['simulated_time'], key=float)} s: {scaling['simulated_time_marginal_linearity']:.2f}, "
        f"ours less the stock stand-in's {scaling['pipeline_marginal_linearity'] or float('nan'):.2f} (1 is linear)"
    )
    print(f"wrote {out / file_name}")
    return 0


def _print_ratio_table(result: dict, repeats: int) -> None:
    machine = result["machine"]
    print(f"\n{machine['cores']} cores, {machine['cpu']}, drake {machine['drake']}; median of {repeats}")
    print(f"{'case':<30} {'real-time factor':>16} {'stock':>8} {'ours / stock':>13} {'simulated s':>12}")
    for name, row in result["tasks"].items():
        print(f"{name:<30} {row['real_time_factor']:16.2f} {row['stock_real_time_factor']:8.2f} {row['ratio_vs_stock']:13.2f} {row['simulated_s']:12.1f}")


def _print_per_system_table(per_system_us: dict) -> None:
    """case -> module -> µs per tick, as one table: a row per module, a column per case."""
    cases = list(per_system_us)
    modules = list(dict.fromkeys(m for table in per_system_us.values() for m in table))
    width = max([len(m) for m in modules] + [40])
    print(f"\n{'our systems, us per tick (under cProfile)':<{width}} " + " ".join(f"{c:>24}" for c in cases))
    for module in modules:
        cells = (per_system_us[c].get(module) for c in cases)
        print(f"{module:<{width}} " + " ".join(f"{'-' if us is None else f'{us:.0f}':>24}" for us in cells))


def _bench_observers(args) -> int:
    from tactile_drake.base.paths import examples_dir
    from tactile_drake.bench.bench_observers import observer_benchmark, write_observer_benchmark
    from tactile_drake.tasks.scenario_file import load_scenario

    contact = load_scenario(examples_dir() / "scenarios" / "stiffness_probe_wood.yaml")
    rows = observer_benchmark(tuple(args.speeds), contact)
    print(f"{'speed':>6} {'peak deg/s':>10} {'false: gravity':>15} {'momentum':>9} {'latency ms: gravity':>20} {'momentum':>9}")
    for r in rows:
        lat = [("-" if r.get(k) is None else f"{1000 * r[k]:.0f}") for k in ("latency_gravity_s", "latency_momentum_s")]
        print(
            f"{r['speed_factor']:>6} {r['peak_speed_deg_per_s']:10.1f} {r['false_detections_gravity']:15d} "
            f"{r['false_detections_momentum']:9d} {lat[0]:>20} {lat[1]:>9}"
        )
    print(f"wrote {write_observer_benchmark(rows, args.out)}")
    return 0


def _bench_arm_model(args) -> int:
    from tactile_drake.bench.bench_arm_model import arm_model_benchmark

    result = arm_model_benchmark(calls=200 if args.quick else 2000, repeats=max(args.repeats, 3))
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"one tick's arm-model evaluations of the {result['arm']} at new angles, {result['calls']} calls, {result['repeats']} repeats:")
    for engine, least in result["us_per_bundle_min"].items():
        print(f"{engine:>10}: {least:6.1f} us least, {result['us_per_bundle_median'][engine]:6.1f} us median")
    print(f"largest difference between the engines' results: {result['max_difference']:.1e}")
    return 0


def _bench_sweep(args) -> int:
    from tactile_drake.bench.bench_sweep import sweep_benchmark

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    quiet = (lambda message: print(message, file=sys.stderr)) if args.json else print
    result = sweep_benchmark(out, args.quick, progress=quiet)
    (out / "bench_sweep.json").write_text(json.dumps(result, indent=2) + "\n")
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"\n{result['runs']} independent {result['task']} runs of {result['duration_s']} s simulated, {result['machine']['cores']} cores")
    for workers, wall in result["wall_s"].items():
        print(f"{workers} worker(s): {wall:7.1f} s, the runs' CPU time {100 * result['cpu_share'][workers]:.0f} % of their wall time")
    print(f"2 workers / 1 worker: {result['ratio_2_over_1']:.2f} (goal <= 0.6); tables identical: {result['tables_identical']}")
    print(f"wrote {out / 'bench_sweep.json'}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="tactile-drake", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a scenario and write summary.json, log.npz, plots")
    run.add_argument("scenario", help="scenario YAML file")
    run.add_argument("--out", required=True, help="output folder")
    run.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    run.add_argument("--html", help="save the Meshcat recording as standalone HTML here")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(func=_cmd_run)
    sweep = sub.add_parser("sweep", help="run many scenarios (a sweep file) on a process pool or a Dask cluster")
    sweep.add_argument("sweep", help="sweep YAML file (a base scenario and the fields to vary)")
    sweep.add_argument("--out", required=True, help="output folder (a rerun into it skips the runs done)")
    sweep.add_argument("--workers", type=int, help="processes of the local pool (default: the cores)")
    sweep.add_argument("--scheduler", help="a Dask scheduler's address, tcp://host:port, to run on instead of the pool")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(func=_cmd_sweep)
    sweep_report = sub.add_parser("sweep-report", help="plots and report.md of a sweep's results.csv")
    sweep_report.add_argument("dir", help="the sweep's output folder")
    sweep_report.set_defaults(func=_cmd_sweep_report)
    calibrate = sub.add_parser("calibrate", help="probe every library material's stiffness")
    calibrate.add_argument("--json", action="store_true", help='print {"sponge": k, ...} in N/m')
    calibrate.set_defaults(func=_cmd_calibrate)
    diagrams = sub.add_parser("diagrams", help="write the Graphviz of every shipped diagram")
    diagrams.add_argument("--out", default="diagrams", help="output folder (default diagrams/)")
    diagrams.set_defaults(func=_cmd_diagrams)
    bench = sub.add_parser("bench", help="benchmarks, measured side by side in one run")
    bench.add_argument(
        "which", nargs="?", default="tasks", choices=["tasks", "observers", "sweep", "arm-model"],
        help="tasks (default): every shipped task against the plant alone, per-system costs, scaling; observers: gravity vs momentum over arm speeds; sweep: one sweep on 1 and on 2 workers; arm-model: one tick's arm-model evaluations through pinocchio and through Drake",
    )
    bench.add_argument("--json", action="store_true", help="tasks, sweep, arm-model: print the results as one JSON object")
    bench.add_argument("--repeats", type=int, default=3, help="tasks: runs of each case (the median is reported); arm-model: timings of each engine (at least 3)")
    bench.add_argument("--materials", nargs="+", help="tasks: the avoidance's materials (default: all five)")
    bench.add_argument("--quick", action="store_true", help="tasks, sweep, arm-model: every run cut short (checks that the bench runs)")
    bench.add_argument(
        "--ratios-only", action="store_true",
        help="tasks: the ratio table alone (ours against the stock stand-in, paired repeats) and our systems' costs on each arm's diagram; no scaling study, no Python floor",
    )
    bench.add_argument("--speeds", type=float, nargs="+", default=[1, 2, 3, 4], help="observers: speed factors")
    bench.add_argument("--out", default="out/bench", help="output folder")
    bench.set_defaults(func=_cmd_bench)
    args = parser.parse_args(argv)
    if args.command == "bench" and args.ratios_only and args.which != "tasks":
        parser.error(f"bench {args.which}: --ratios-only is an option of bench tasks")
    try:
        return args.func(args)
    except ScenarioError as e:
        print(f"tactile-drake: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
