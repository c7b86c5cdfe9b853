"""`tactile-drake bench`: what each shipped task costs, beside what its physics alone costs.

For each task (and, for tactile avoidance, each material from sponge to aluminium) it runs the
shipped scenario with our systems, then the same plant, objects, contact model and time step
with our systems replaced by a stock C++ stand-in (`stock_stand_in`), side by side in one
process, several times: the real-time factor of each, their ratio, and the cost of each of our
systems per tick (`per_system_us`). The scaling study times the press over 5-60 s simulated,
with 1, 5 and 20 untouched objects in the scene, 20 objects for 60 s (the load case), and the
sponge log at three hydroelastic resolutions. The Python floor (`bench_floor`) measures what
pydrake's dispatch of one idle Python system costs a tick, and so the least ratio to stock a
diagram of our systems' number can reach. `ratios` (`bench --ratios-only`) is the ratio table
alone, with our systems' costs on each arm's diagram. Nothing here is a timed test: machines are
noisy, so only ratios measured side by side mean anything.
"""

import copy
import cProfile
import dataclasses
import pstats
import subprocess
import sys
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from tactile_drake.bench.bench_floor import python_floor
from tactile_drake.bench.stock_stand_in import stand_in
from tactile_drake.core.scenario import Scenario
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.simulation import collect_log, simulate
from tactile_drake.runs.diagrams import build_station, shipped_scenarios
from tactile_drake.runs.runner import run

MATERIALS = ("sponge", "rubber_sponge", "rubber", "wood", "aluminium")


def shipped_scenario(task_name: str) -> Scenario:
    """The scenario a task ships (its diagram's in diagrams/). The bench builds it without the
    task's `prepare` (the stiffness probe's builder then takes k_r unscaled): it times the run,
    not the calibration."""
    return load_scenario(shipped_scenarios()[task_name])


@dataclasses.dataclass
class Timed:
    wall_s: float
    simulated_s: float

    @property
    def real_time_factor(self) -> float:
        return self.simulated_s / self.wall_s


def run_ours(scenario: Scenario):
    """One run of the scenario's diagram: (Timed, station, log)."""
    station = build_station(scenario)
    _, wall_s, context = simulate(station, scenario.duration_s, scenario.seed, progress=False)
    return Timed(wall_s, float(context.get_time())), station, collect_log(station, context)


def run_stock(scenario: Scenario, station, log: dict, simulated_s: float) -> Timed:
    """The stock stand-in (`stock_stand_in.stand_in`) over the same simulated time as our run."""
    diagram = stand_in(scenario, station, log)
    simulator = Simulator(diagram)
    start = time.perf_counter()
    simulator.AdvanceTo(simulated_s)
    return Timed(time.perf_counter() - start, simulated_s)


def per_system_us(scenario: Scenario) -> dict:
    """Each of our systems' cost per tick (period of the sensors), in µs, measured under cProfile
    on one run: the time of the callbacks that Drake calls in the system's module (its updates,
    its output calculations, and the C++ they call), over the ticks simulated. The profiler slows
    Python down, so these are upper figures; `share_of_wall` is each one's part of the run."""
    station = build_station(scenario)
    profiler = cProfile.Profile()
    profiler.enable()
    _, wall_s, context = simulate(station, scenario.duration_s, scenario.seed, progress=False)
    profiler.disable()
    ticks = float(context.get_time()) / scenario.sensor.period_s
    stats = pstats.Stats(profiler).stats
    by_module = {}
    for (filename, _, _), (_, _, _, _, callers) in stats.items():
        if "tactile_drake" not in filename:
            continue
        # Drake calls a system's callbacks from C++, which the profiler does not see: their caller
        # is `simulate` (which called AdvanceTo), or pydrake's wrappers. A call from another of our
        # functions is counted in that function.
        from_drake = [ct for caller, (_, _, _, ct) in callers.items() if "tactile_drake" not in caller[0] or caller[2] == "simulate"]
        if from_drake:
            module = filename.split("tactile_drake/")[-1].removesuffix(".py")
            by_module[module] = by_module.get(module, 0.0) + sum(from_drake)
    total_s = sum(by_module.values())
    return {
        "per_tick_us": {m: round(1e6 * s / ticks, 1) for m, s in sorted(by_module.items(), key=lambda kv: -kv[1])},
        "share_of_wall": {m: round(s / wall_s, 3) for m, s in sorted(by_module.items(), key=lambda kv: -kv[1])},
        "ours_share_of_wall": round(total_s / wall_s, 3),
    }


def _spread(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max())}


def task_benchmark(scenario: Scenario, repeats: int):
    """Ours and the stock stand-in, alternated `repeats` times in this process: (the figures,
    and the last run's station and log, which the Python floor's stand-in replays)."""
    ours, stock = [], []
    for _ in range(repeats):
        timed, station, log = run_ours(scenario)
        ours.append(timed)
        stock.append(run_stock(scenario, station, log, timed.simulated_s))
    rtf = _spread([t.real_time_factor for t in ours])
    stock_rtf = _spread([t.real_time_factor for t in stock])
    ratios = [o.wall_s / s.wall_s for o, s in zip(ours, stock)]
    figures = {
        "real_time_factor": rtf["median"],
        "stock_real_time_factor": stock_rtf["median"],
        "ratio_vs_stock": float(np.median(ratios)),
        "real_time_factor_spread": rtf,
        "stock_real_time_factor_spread": stock_rtf,
        "wall_s": _spread([t.wall_s for t in ours]),
        "simulated_s": ours[0].simulated_s,
        "repeats": repeats,
    }
    return figures, station, log


def benchmark_cases(materials=MATERIALS) -> dict:
    """name -> scenario: every shipped task, tactile avoidance on each material."""
    cases = {name: shipped_scenario(name) for name in ("press", "stiffness_probe", "minimum_impedance", "extended_impedance")}
    log = shipped_scenario("tactile_avoidance")
    for material in materials:
        scenario = copy.deepcopy(log)
        scenario.objects[0].material = material
        cases[f"tactile_avoidance_{material}"] = scenario
    return cases


def _fresh_python(code: str):
    """Runs `code` in a fresh Python: (the lines it printed, its peak resident memory in MB)."""
    probe = code + "\nimport resource; print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    lines = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout.strip().splitlines()
    return lines[:-1], int(lines[-1]) / 1024.0


# Simulated times, object counts and resolution scales of the scaling study; `quick` ones for the
# test that the bench runs and reports every key.
DURATIONS_S = (5.0, 15.0, 30.0, 60.0)
OBJECT_COUNTS = (1, 5, 20)
RESOLUTION_SCALES = (0.5, 1.0, 2.0)
QUICK_DURATION_S = 0.6


def scaling(repeats: int = 1, quick: bool = False) -> dict:
    """Cost against simulated time (the press, which holds its force to the end: wall time per
    simulated second, peak memory of a fresh process, and the logs' own size), against the number
    of untouched objects, under load (`load_run`: 20 objects for 60 s), and the sponge log at
    three hydroelastic resolution hints (speed, and what the coarser or finer contact does to the
    force and the contour)."""
    press = shipped_scenario("press")
    durations = (QUICK_DURATION_S, 2 * QUICK_DURATION_S) if quick else DURATIONS_S
    log_bytes_per_s = _log_width(press) * 8 / press.sensor.period_s
    by_time = {}
    for duration in durations:
        scenario = copy.deepcopy(press)
        scenario.duration_s = duration
        runs = [run_ours(scenario) for _ in range(repeats)]
        walls = [timed.wall_s for timed, _, _ in runs]
        code = (
            "from tactile_drake.bench.bench_tasks import shipped_scenario, run_ours\n"
            f"s = shipped_scenario('press'); s.duration_s = {duration}\nrun_ours(s)"
        )
        wall = float(np.median(walls))
        by_time[str(duration)] = {
            "wall_s": wall,
            "wall_s_per_simulated_s": wall / duration,
            "peak_rss_mb": _fresh_python(code)[1],
            "log_mb": duration * log_bytes_per_s / 1e6,
        }
    per_s = [v["wall_s_per_simulated_s"] for v in by_time.values()]
    marginal = marginal_cost_s_per_s(list(map(float, by_time)), [v["wall_s"] for v in by_time.values()])
    # The physics' own cost varies over the press (its stand-in's marginal cost does): the stand-in
    # of the longest run, timed to each duration, and ours less it, the pipeline's own.
    _, station, log = runs[-1]
    stock_walls = [run_stock(scenario, station, log, duration).wall_s for duration in durations]
    stock_marginal = marginal_cost_s_per_s(durations, stock_walls)
    pipeline_marginal = [ours - stock for ours, stock in zip(marginal, stock_marginal)]
    rss = [v["peak_rss_mb"] - v["log_mb"] for v in by_time.values()]
    by_objects = {}
    for count in OBJECT_COUNTS:
        scenario = copy.deepcopy(press)
        scenario.duration_s = QUICK_DURATION_S if quick else 5.0
        scenario.objects = scenario.objects + [far_sphere(i) for i in range(count - 1)]
        by_objects[str(count)] = {"wall_s": float(np.median([run_ours(scenario)[0].wall_s for _ in range(repeats)]))}
    by_resolution = {}
    load = load_run(LOAD_OBJECTS, QUICK_DURATION_S if quick else LOAD_DURATION_S, log_bytes_per_s)
    for scale in RESOLUTION_SCALES:
        scenario = shipped_scenario("tactile_avoidance")
        scenario.objects[0].material = "sponge"
        scenario.contact_resolution_scale = scale
        if quick:
            scenario.duration_s = QUICK_DURATION_S
        start = time.perf_counter()
        summary = run(scenario, f"out/bench/resolution_{scale}", progress=False, plots=False).summary
        by_resolution[str(scale)] = {
            "wall_s": time.perf_counter() - start,
            "real_time_factor": summary["real_time_factor"],
            "end_time_s": summary["end_time_s"],
            "max_contact_force_n": summary["max_contact_force_n"],
            "mean_contact_force_n": summary["mean_contact_force_n"],
            "contour_error_max_m": summary["contour_error_max_m"],
            "stiffness_estimate_n_per_m": summary["stiffness_estimate_n_per_m"],
            "target_reached": summary["target_reached"],
        }
    return {
        "simulated_time": by_time,
        # the largest over the smallest wall time per simulated second (1 is linear; the press's
        # cheap approach weighs more in a short run, so this is above 1 even for linear cost)
        "simulated_time_linearity": float(max(per_s) / min(per_s)),
        # wall time per simulated second between successive durations (the cost of each further
        # stretch of the hold), and the largest over the smallest: 1 is linear
        "simulated_time_marginal_s_per_s": marginal,
        "simulated_time_marginal_linearity": float(max(marginal) / min(marginal)),
        # the same of the stock stand-in, and of ours less it (the pipeline's own cost)
        "stock_marginal_s_per_s": stock_marginal,
        "pipeline_marginal_s_per_s": pipeline_marginal,
        "pipeline_marginal_linearity": float(max(pipeline_marginal) / min(pipeline_marginal)) if min(pipeline_marginal) > 0 else None,
        # peak memory less the logs' own size, largest less smallest (MB)
        "memory_beyond_logs_growth_mb": float(max(rss) - min(rss)),
        "objects": by_objects,
        "load": load,
        "resolution_hint_scale": by_resolution,
    }


def marginal_cost_s_per_s(durations_s, walls_s) -> list:
    """Wall seconds per simulated second between successive runs: (w_i+1 - w_i) / (T_i+1 - T_i).
    Constant where the cost is linear in simulated time, whatever a run's fixed start costs."""
    t, w = np.asarray(durations_s, dtype=float), np.asarray(walls_s, dtype=float)
    return [float(x) for x in np.diff(w) / np.diff(t)]


# The load case: this many objects in the scene (one pressed, the rest untouched) for this long.
LOAD_OBJECTS = 20
LOAD_DURATION_S = 60.0


def load_run(count: int, duration_s: float, log_bytes_per_s: float) -> dict:
    """The press with `count` objects in the scene for `duration_s`, in a fresh process: its
    status, wall time, and its peak memory beside that of the same scene over a tenth of the time
    (flat memory: the growth is the logs' own size, `log_mb_beyond_a_tenth`, from the press's
    `log_bytes_per_s`)."""
    code = (
        "import tempfile, time\nfrom tactile_drake.bench.bench_tasks import shipped_scenario, far_sphere\n"
        "from tactile_drake.runs.runner import run\n"
        "s = shipped_scenario('press'); s.duration_s = {duration}\n"
        f"s.objects = s.objects + [far_sphere(i) for i in range({count - 1})]\n"
        "start = time.perf_counter(); r = run(s, tempfile.mkdtemp(), progress=False, plots=False)\n"
        "print(r.summary['status'], r.summary['end_time_s'], time.perf_counter() - start)"
    )
    short, full = (_fresh_run(code.format(duration=d)) for d in (duration_s / 10.0, duration_s))
    return {
        "objects": count,
        "simulated_s": full["simulated_s"],
        "status": full["status"],
        "wall_s": full["wall_s"],
        "peak_rss_mb": full["peak_rss_mb"],
        "peak_rss_mb_at_a_tenth": short["peak_rss_mb"],
        "log_mb_beyond_a_tenth": duration_s * 0.9 * log_bytes_per_s / 1e6,
    }


def _fresh_run(code: str) -> dict:
    """Runs `code` (which prints status, simulated seconds and wall seconds) in a fresh Python:
    those and its peak resident memory (MB)."""
    lines, peak_rss_mb = _fresh_python(code)
    status, simulated_s, wall_s = lines[-1].split()
    return {"status": status, "simulated_s": float(simulated_s), "wall_s": float(wall_s), "peak_rss_mb": peak_rss_mb}


def machine() -> dict:
    """Cores, CPU model, drake and Python versions: what the figures were measured on."""
    import importlib.metadata
    import os
    import platform

    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), platform.processor()) if os.path.exists("/proc/cpuinfo") else platform.processor()
    return {"cores": os.cpu_count(), "cpu": model, "drake": importlib.metadata.version("drake"), "python": platform.python_version()}


def task_table(cases: dict, repeats: int, quick: bool, progress=print):
    """Every case against its stock stand-in (`task_benchmark`), cut short where `quick`:
    (name -> figures, name -> the last run's (station, log))."""
    tasks, last_runs = {}, {}
    for name, scenario in cases.items():
        if quick:
            scenario.duration_s = min(scenario.duration_s, QUICK_DURATION_S)
        tasks[name], *last_runs[name] = task_benchmark(scenario, repeats)
        progress(f"{name}: real-time factor {tasks[name]['real_time_factor']:.2f}, stock {tasks[name]['stock_real_time_factor']:.2f}, ratio {tasks[name]['ratio_vs_stock']:.2f}")
    return tasks, last_runs


def main_case(cases: dict) -> str:
    """The main demo's case: the first tactile avoidance (the wooden log where it is one)."""
    return next(n for n in cases if n.startswith("tactile_avoidance"))


def benchmark(repeats: int = 3, materials=MATERIALS, quick: bool = False, progress=print) -> dict:
    """The whole bench: every case's times against its stock stand-in, our systems' costs on the
    main demo's diagram (the wooden log), and the scaling study."""
    cases = benchmark_cases(materials)
    tasks, last_runs = task_table(cases, repeats, quick, progress)
    main_name = main_case(cases)
    main = cases[main_name]
    systems = per_system_us(main)
    progress("per-system costs measured")
    station, log = last_runs[main_name]
    floor = python_floor(main, station, log, tasks[main_name]["simulated_s"], repeats)
    progress(f"Python floor: {floor['per_python_system_us_per_tick']:.1f} us a tick per idle system, {floor['python_systems_in_ours']} of ours: ratio to stock at least {floor['floor_ratio_vs_stock']:.2f}")
    return {
        "tasks": tasks,
        "python_floor": floor,
        "per_system_us": systems["per_tick_us"],
        "per_system_share_of_wall": systems["share_of_wall"],
        "ours_share_of_wall": systems["ours_share_of_wall"],
        "scaling": scaling(1, quick),
        "machine": machine(),
    }


# Beside the main demo's (the elastic arm), the cases whose systems `ratios` costs: the WAM's
# and the planar arm's.
OTHER_ARMS_CASES = ("minimum_impedance", "extended_impedance")


def ratios(repeats: int = 3, materials=MATERIALS, quick: bool = False, progress=print) -> dict:
    """The per-task ratio table alone (`tactile-drake bench --ratios-only`): every case's times
    against its stock stand-in, paired and alternated `repeats` times, and our systems' costs
    (`per_system_us`) on each arm's diagram: the main demo's, the WAM's and the planar arm's,
    case name -> module -> µs per tick. No scaling study, no Python floor."""
    cases = benchmark_cases(materials)
    tasks, _ = task_table(cases, repeats, quick, progress)
    systems = {name: per_system_us(cases[name]) for name in (main_case(cases), *OTHER_ARMS_CASES)}
    progress("per-system costs measured")
    return {
        "tasks": tasks,
        "per_system_us": {name: s["per_tick_us"] for name, s in systems.items()},
        "per_system_share_of_wall": {name: s["share_of_wall"] for name, s in systems.items()},
        "ours_share_of_wall": {name: s["ours_share_of_wall"] for name, s in systems.items()},
        "machine": machine(),
    }


def _log_width(scenario: Scenario) -> int:
    station = build_station(scenario)
    return sum(logger.get_input_port().size() for logger in station.loggers.values()) + 1


def far_sphere(i: int):
    from tactile_drake.world.object_spec import ObjectSpec

    return ObjectSpec(name=f"far_sphere_{i}", shape="sphere", size_m=[0.03], position_m=[1.0 + 0.1 * i, 1.0, 0.0], material="wood")

